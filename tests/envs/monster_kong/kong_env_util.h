#pragma once
// Monster Kong helpers shared by the tests: the shipped maps, batches, layouts from inline maps.

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "batch_envs/registry.h"
#include "batch_envs/vector_env.h"
#include "core/rng.h"
#include "envs/monster_kong/env.h"
#include "envs/monster_kong/level_solver.h"
#include "envs/monster_kong/map_file.h"
#include "io/text_file.h"

namespace shoal::testing {

// Names ("monster_kong/x.csv") of every map shipped in maps/monster_kong, sorted.
inline std::vector<std::string> shipped_kong_maps() {
  const auto dir = std::filesystem::path(find_map_file("monster_kong/target.csv")).parent_path();
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".csv")
      names.push_back("monster_kong/" + e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::unique_ptr<BatchEnv> make_kong(int64_t n, nlohmann::json config,
                                           ParallelConfig parallel = {},
                                           AutoresetMode mode = AutoresetMode::NextStep) {
  MakeOptions options;
  options.num_envs = n;
  options.autoreset = mode;
  options.config = std::move(config);
  options.parallel = parallel;
  return make_env("MonsterKong-v0", options);
}

// Uniform random actions for every env of step t, from env i's policy stream (key i, `salt`).
inline void random_kong_actions(std::vector<int32_t>& actions, uint32_t salt, int t) {
  for (std::size_t i = 0; i < actions.size(); ++i) {
    CounterRng rng(static_cast<uint64_t>(i), salt, static_cast<uint32_t>(t), RngStream::Policy);
    actions[i] = static_cast<int32_t>(rng.uniform_int(kKongNumActions));
  }
}

inline const MonsterKongState& kong_state(const BatchEnv& env) {
  return dynamic_cast<const VectorEnv<MonsterKongEnv>&>(env).state();
}

// A layout from map text (rows of comma-separated codes).
inline KongLayout kong_layout(const std::string& text, bool mirror = false) {
  return build_kong_layout(parse_kong_map(text, "inline"), mirror);
}

// The body a reset puts on the map's own start (no randomization).
inline KongBody kong_spawn(const KongLayout& l, const KongParams& p = {}) {
  return kong_start_body(l, p);
}

}  // namespace shoal::testing
