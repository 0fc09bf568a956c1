#pragma once
// Generalization to unseen Monster Kong levels (docs/generalization.md), Procgen's protocol: a
// policy trained on a range of generated levels is scored on those levels, on a disjoint range
// of test levels, on the shipped target map (which no run trains on) and on the other shipped
// maps, each with the sampled policy at the training action repeat (4) and at the paper's
// inference repeat (1), under the 500-action cap.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "learners/a3c/a3c_config.h"

namespace shoal::a3c {

// One evaluation set: a name and the env keys that select it ("levels" or "maps").
struct EvalSet {
  std::string name;
  nlohmann::json env;
};

// The sets of the protocol: "train" (the training range), "test", "target" and one per other
// shipped map ("map:<file>").
std::vector<EvalSet> generalization_sets(const nlohmann::json& train_levels,
                                         const nlohmann::json& test_levels);

// Success of a set at one action repeat, with the episodes of each level or map it played.
struct SetScore {
  std::string set;
  std::int32_t repeat = 4;
  std::int64_t episodes = 0, successes = 0;
  double success() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
  std::vector<std::int32_t> groups;  // level ids (or map indices) played
  std::vector<std::int64_t> group_episodes, group_successes;
};

// Scores params on `set` at `repeat`: `episodes` envs, one episode each, seeds seed + i.
SetScore score_set(const A3cConfig& cfg, std::span<const float> params, const EvalSet& set,
                   std::int32_t repeat, std::int64_t episodes, std::uint64_t seed);

// The env config of cfg with a set's keys in place of its maps or levels.
nlohmann::json set_env_config(const A3cConfig& cfg, const EvalSet& set, std::int32_t repeat);

// Per-level rows "set,repeat,level,episodes,successes" of the scores, header first.
std::string per_level_csv(const std::vector<SetScore>& scores);

}  // namespace shoal::a3c
