#pragma once
// Fish maze helpers shared by the env tests: making batches, a goal-seeking noisy policy, and
// reading a batch's outputs for one env.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "batch_envs/registry.h"
#include "core/rng.h"
#include "envs/fish_maze/fish_maze_reference.h"
#include "envs/fish_maze/map_file.h"
#include "io/text_file.h"

namespace shoal::testing {

inline std::unique_ptr<BatchEnv> make_fish(int64_t n, AutoresetMode mode,
                                           nlohmann::json config = {},
                                           ParallelConfig parallel = {}) {
  MakeOptions options;
  options.num_envs = n;
  options.autoreset = mode;
  options.config = config.is_null() ? nlohmann::json::object() : config;
  options.parallel = parallel;
  return make_env("FishMaze-v0", options);
}

// Moves toward the goal with probability 3/4, else uniformly; a pure function of its counters
// so that every test run and every thread count sees the same actions.
class NoisyGoalPolicy {
 public:
  explicit NoisyGoalPolicy(const MazeMap& map)
      : map_(map), to_goal_(maze_distances(map, map.cells_of(MazeCell::Goal))) {}
  int32_t act(int32_t cell, uint64_t env, uint32_t t) const {
    CounterRng rng(env, 0, t, RngStream::Policy);
    if (rng.uniform_int(4) == 0) return static_cast<int32_t>(rng.uniform_int(4));
    int best = 0;
    for (int a = 1; a < 4; ++a)
      if (to_goal_[map_.neighbour(cell, a)] < to_goal_[map_.neighbour(cell, best)]) best = a;
    return best;
  }

 private:
  const MazeMap& map_;
  std::vector<int32_t> to_goal_;
};

inline FishOutput batch_output(const BatchEnv& env, int64_t i) {
  FishOutput out;
  out.obs = env.observation<int32_t>()[i];
  out.reward = env.reward()[i];
  out.terminated = env.terminated()[i];
  out.truncated = env.truncated()[i];
  out.episode_return = env.episode_return()[i];
  out.episode_length = env.episode_length()[i];
  out.errors = env.info("errors")[i];
  out.has_final_obs = !env.final_mask().empty() && env.final_mask()[i];
  if (out.has_final_obs)
    out.final_obs = reinterpret_cast<const int32_t*>(env.final_observation_bytes().data())[i];
  return out;
}

inline bool same(const FishOutput& a, const FishOutput& b) {
  return a.obs == b.obs && a.reward == b.reward && a.terminated == b.terminated &&
         a.truncated == b.truncated && a.episode_return == b.episode_return &&
         a.episode_length == b.episode_length && a.errors == b.errors &&
         a.has_final_obs == b.has_final_obs && (!a.has_final_obs || a.final_obs == b.final_obs);
}

inline std::string describe(const FishOutput& o) {
  return "obs " + std::to_string(o.obs) + " r " + std::to_string(o.reward) + " term " +
         std::to_string(o.terminated) + " trunc " + std::to_string(o.truncated) + " ret " +
         std::to_string(o.episode_return) + " len " + std::to_string(o.episode_length) + " err " +
         std::to_string(o.errors) + " final " + std::to_string(o.has_final_obs) + "/" +
         std::to_string(o.final_obs);
}

}  // namespace shoal::testing
