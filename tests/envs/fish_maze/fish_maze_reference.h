#pragma once
// A plain, one-env fish maze written for readability: rows and columns instead of tables, the
// autoreset rules those of ReferenceEpisodes (reference_episodes.h). The SoA kernel must match
// it exactly.

#include <cstdint>
#include <vector>

#include "batch_envs/autoreset.h"
#include "batch_envs/reference_episodes.h"
#include "envs/fish_maze/map_file.h"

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
  friend class ReferenceEpisodes;
  void start_episode(CounterRng& rng);
  void clear_stats() { errors_ = 0; }
  Move move(int action, CounterRng& rng);
  void keep_final() { final_obs_ = row_ * map_.cols + col_; }
  FishOutput snapshot() const;

  const MazeMap& map_;
  std::vector<uint8_t> main_path_;
  float step_reward_, goal_reward_;
  ReferenceEpisodes episodes_;

  int32_t row_ = 0, col_ = 0;
  int32_t errors_ = 0;
  int32_t final_obs_ = 0;
};

}  // namespace shoal::testing
