#pragma once
// A plain, one-env MNIST game written for readability: ops applied as arithmetic on the digit,
// images picked from per-digit lists built by scanning the labels, the autoreset rules those of
// ReferenceEpisodes (reference_episodes.h). The SoA kernel must match it exactly (same draws from
// the same counters).

#include <cstdint>
#include <string>
#include <vector>

#include "batch_envs/autoreset.h"
#include "batch_envs/reference_episodes.h"
#include "core/rng.h"
#include "io/mnist_files.h"

namespace shoal::testing {

struct MnistOutput {
  int32_t digit = 0, image = 0, goal = 0, goal_image = 0;
  float reward = 0;
  bool terminated = false, truncated = false;
  float episode_return = 0;
  int32_t episode_length = 0;
  bool has_final_obs = false;
  int32_t final_image = 0;  // index mode: the terminal image id
};

class MnistGameReference {
 public:
  // ops: e.g. {"-1", "+1"}; targets: goal digits.
  MnistGameReference(const MnistSet& set, std::vector<std::string> ops,
                     std::vector<int32_t> targets, int32_t max_episode_steps, AutoresetMode mode);
  MnistOutput reset(uint64_t seed);
  MnistOutput step(int action);
  MnistOutput reset_next_episode();

 private:
  friend class ReferenceEpisodes;
  void start_episode(CounterRng& rng);
  void clear_stats() {}
  Move move(int action, CounterRng& rng);
  void keep_final() { final_image_ = image_; }
  int32_t random_image(int32_t digit, CounterRng& rng) const;
  MnistOutput snapshot() const;

  std::vector<std::vector<int32_t>> images_of_;  // [digit] ids in increasing order
  std::vector<std::string> ops_;
  std::vector<int32_t> targets_;
  ReferenceEpisodes episodes_;

  int32_t digit_ = 0, image_ = 0, goal_ = 0, goal_image_ = 0;
  int32_t final_image_ = 0;
};

}  // namespace shoal::testing
