#include "learners/a3c/generalization.h"

#include <map>

#include "learners/a3c/evaluate.h"

namespace shoal::a3c {

std::vector<EvalSet> generalization_sets(const nlohmann::json& train_levels,
                                         const nlohmann::json& test_levels) {
  std::vector<EvalSet> sets = {{"train", {{"levels", train_levels}}},
                               {"test", {{"levels", test_levels}}},
                               {"target", {{"maps", {"monster_kong/target.csv"}}}}};
  for (const char* name : {"fire_1a", "fire_1b", "fire_2a", "fire_2b", "fire_3", "ladder_1a",
                           "ladder_1b", "ladder_2a", "ladder_2b", "ladder_3"})
    sets.push_back(
        {std::string("map:") + name, {{"maps", {std::string("monster_kong/") + name + ".csv"}}}});
  return sets;
}

nlohmann::json set_env_config(const A3cConfig& cfg, const EvalSet& set, std::int32_t repeat) {
  nlohmann::json env = cfg.env;
  env.erase("maps");
  env.erase("levels");
  env.erase("map_weights");
  for (const auto& [key, value] : set.env.items()) env[key] = value;
  // The protocol: no start randomization, the 500-action cap at either repeat.
  env["rpp"] = env["spr"] = env["fm"] = false;
  env["action_repeat"] = repeat;
  env["max_episode_steps"] = 500;
  return env;
}

SetScore score_set(const A3cConfig& cfg, std::span<const float> params, const EvalSet& set,
                   std::int32_t repeat, std::int64_t episodes, std::uint64_t seed) {
  const auto outcomes =
      evaluate_episodes(cfg, params, set_env_config(cfg, set, repeat), episodes, seed);
  SetScore s;
  s.set = set.name;
  s.repeat = repeat;
  std::map<std::int32_t, std::pair<std::int64_t, std::int64_t>> by_group;
  for (const auto& o : outcomes) {
    ++s.episodes;
    s.successes += o.success;
    auto& g = by_group[o.group];
    ++g.first;
    g.second += o.success;
  }
  for (const auto& [group, counts] : by_group) {
    s.groups.push_back(group);
    s.group_episodes.push_back(counts.first);
    s.group_successes.push_back(counts.second);
  }
  return s;
}

std::string per_level_csv(const std::vector<SetScore>& scores) {
  std::string out = "set,repeat,level,episodes,successes\n";
  for (const auto& s : scores)
    for (std::size_t k = 0; k < s.groups.size(); ++k)
      out += s.set + "," + std::to_string(s.repeat) + "," + std::to_string(s.groups[k]) + "," +
             std::to_string(s.group_episodes[k]) + "," + std::to_string(s.group_successes[k]) +
             "\n";
  return out;
}

}  // namespace shoal::a3c
