#pragma once
// A plain, one-env fish maze written for readability: rows and columns instead of tables, the
// autoreset rules spelled out as in README's engine contract (Autoreset). The SoA kernel must match it exactly.

#include <cstdint>
#include <vector>

#include "batch_envs/autoreset.h"
#include "io/maze_map.h"

namespace shoal::testing {

struct FishOutput {
  int32_t obs = 0;
  float reward = 0;
  bool terminated = false, truncated = false;
  float episode_return = 0;
  int32_t episode_length = 0;
  int32_t errors = 0;
  bool has_final_obs = false;
  int32_t final_obs = 0;
};

class FishMazeReference {
 public:
  FishMazeReference(const MazeMap& map, float step_reward, float goal_reward,
                    int32_t max_episode_steps, AutoresetMode mode);
  FishOutput reset(uint64_t seed);
  FishOutput step(int action);
  // reset(mask) of this env: its next episode begins now.
  FishOutput reset_next_episode();

 private:
  void start_episode();
  FishOutput snapshot() const;

  const MazeMap& map_;
  std::vector<uint8_t> main_path_;
  float step_reward_, goal_reward_;
  int32_t max_steps_;
  AutoresetMode mode_;

  uint64_t seed_ = 0;
  uint32_t episode_ = 0;
  int32_t row_ = 0, col_ = 0;
  float reward_ = 0, return_ = 0;
  int32_t length_ = 0, errors_ = 0;
  bool terminated_ = false, truncated_ = false;
  bool ended_last_step_ = false;
  bool has_final_ = false;
  int32_t final_obs_ = 0;
};

}  // namespace shoal::testing
