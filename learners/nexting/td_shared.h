#pragma once
// One shared weight set of P predictions (Modayil et al.'s "thousands of predictions from one
// feature vector"), fed by E streams (envs). Each stream keeps its own traces; the transitions
// of one call are applied in stream order 0..E-1, prediction by prediction.

#include <cstdint>
#include <span>

#include "kernels/aligned_buffer.h"
#include "kernels/parallel_for.h"
#include "learners/nexting/feature_check.h"
#include "learners/nexting/td_config.h"

namespace shoal {

class TdShared {
 public:
  // Throws ConfigError on a bad config or num_streams < 1. Weights start at 0.
  TdShared(TdConfig config, int64_t num_streams);

  const TdConfig& config() const { return config_; }
  int64_t num_streams() const { return num_streams_; }
  int64_t num_predictions() const { return config_.num_predictions(); }
  int64_t num_features() const { return config_.num_features; }

  // The weights, (P x n) row-major; the traces of stream s, (P x n).
  std::span<float> weights() { return theta_.span(); }
  std::span<const float> weights() const { return theta_.span(); }
  std::span<const float> traces(int64_t stream) const;
  float predict(int64_t p, const int32_t* active) const;

  // One transition per stream: active and next_active are (E x m), cumulant is (E x P), kind
  // is (E). Parallel over predictions (each prediction's rows are independent), so results do
  // not depend on threads or chunk. Throws InvalidArgument, changing nothing, on bad input.
  void update(std::span<const int32_t> active, std::span<const float> cumulant,
              std::span<const int32_t> next_active, std::span<const TdTransition> kind,
              const ParallelConfig& parallel = {});

  // Bytes an update reads and writes when every weight and trace is touched once (the
  // memory-bandwidth roofline of one update with E = 1): P x n x 4 bytes x (2 + 2 E).
  double bytes_per_update() const;

 private:
  TdConfig config_;
  int64_t num_streams_;
  AlignedBuffer<float> theta_;  // (P x n)
  AlignedBuffer<float> trace_;  // (E x P x n)
  FeatureChecker checker_;
};

}  // namespace shoal
