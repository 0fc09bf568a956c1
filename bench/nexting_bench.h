#pragma once
// Benchmarks of the nexting learners behind `shoal nexting bench`:
//   fish learning: greedy policy + env step + K-timescale TD(lambda) update, fish-steps/s;
//   Modayil's scale: P predictions from one shared binary feature vector, updates/s (Hz) and
//   the fraction of the memory roofline (every weight and trace read and written once).

#include <cstdint>

namespace shoal {

struct FishLearningBench {
  int64_t num_fish = 4096;
  int threads = 2;
  double seconds = 0.5;  // per repetition
  int repetitions = 5;   // the median is reported
};
// Median fish-steps (one fish, one step, its update) per second.
double bench_fish_learning(const FishLearningBench& options);

struct ModayilBench {
  int64_t num_features = 6000;  // including the bias feature
  int32_t num_active = 458;     // 457 sensor features + bias
  int64_t num_predictions = 2160;
  int threads = 2;
  double seconds = 0.5;
  int repetitions = 5;
};
struct ModayilResult {
  double updates_per_s = 0;     // median
  double bytes_per_update = 0;  // P x n x 16: weight and trace, each read and written
  double membw_gbs = 0;         // copy bandwidth with the same threads
  double bw_fraction = 0;       // updates_per_s * bytes_per_update / membw
};
// Timescales cycle through 0, 0.8, 0.95, 0.9875 (Modayil et al.); lambda 0.9, alpha 0.1 / m.
// The synthetic stream is drawn before timing, so only updates are timed.
ModayilResult bench_modayil(const ModayilBench& options);

}  // namespace shoal
