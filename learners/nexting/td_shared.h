#pragma once
// One shared weight set of P predictions (Modayil et al.'s "thousands of predictions from one
// feature vector"), fed by E streams (envs). Each stream keeps its own traces; the transitions
// of one call are applied in stream order 0..E-1, prediction by prediction.
//
// Predictions with the same gamma share one trace row per stream (the trace does not depend on
// the cumulant or the weights), so 540 signals x 4 timescales keep 4 trace rows, not 2160; the
// result is bit for bit that of one trace per prediction.

#include <cstdint>
#include <span>
#include <vector>

#include "core/aligned_buffer.h"
#include "core/parallel_for.h"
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

  // The weights, (P x n) row-major; the trace (n) prediction p uses in stream s.
  std::span<float> weights() { return theta_.span(); }
  std::span<const float> weights() const { return theta_.span(); }
  std::span<const float> trace(int64_t stream, int64_t p) const;
  int64_t num_trace_groups() const { return num_groups_; }
  float predict(int64_t p, const int32_t* active) const;

  // One transition per stream: active and next_active are (E x m), cumulant is (E x P), kind
  // is (E). Parallel over predictions (each prediction's rows are independent), so results do
  // not depend on threads or chunk. Throws InvalidArgument, changing nothing, on bad input.
  void update(std::span<const int32_t> active, std::span<const float> cumulant,
              std::span<const int32_t> next_active, std::span<const TdTransition> kind,
              const ParallelConfig& parallel = {});

  // Bytes an update reads and writes when every weight and every trace row is read and written
  // once (the memory-bandwidth roofline): (P + E x G) x n x 8 bytes, G distinct gammas.
  double bytes_per_update() const;

 private:
  TdConfig config_;
  int64_t num_streams_;
  AlignedBuffer<float> theta_;      // (P x n)
  AlignedBuffer<float> trace_;      // (E x G x n), one row per stream and distinct gamma
  std::vector<int32_t> group_;      // (P) trace row of each prediction
  std::vector<float> group_gamma_;  // (G)
  int64_t num_groups_ = 0;
  FeatureChecker checker_;
};

}  // namespace shoal
