#pragma once
// A batch of independent TD(lambda) learners, one weight set of P predictions per agent (e.g.
// one per fish), updated together by one call per env step.

#include <cstdint>
#include <span>

#include "core/aligned_buffer.h"
#include "core/parallel_for.h"
#include "learners/nexting/feature_check.h"
#include "learners/nexting/td_config.h"

namespace shoal {

class TdAgentBatch {
 public:
  // Throws ConfigError on a bad config (see validate) or num_agents < 1. Weights start at 0.
  TdAgentBatch(TdConfig config, int64_t num_agents);

  const TdConfig& config() const { return config_; }
  int64_t num_agents() const { return num_agents_; }
  int64_t num_predictions() const { return config_.num_predictions(); }
  int64_t num_features() const { return config_.num_features; }

  // Agent i's weights, (P x n) row-major. Writable so that a caller can set initial values.
  std::span<float> weights(int64_t agent);
  std::span<const float> weights(int64_t agent) const;
  std::span<const float> traces(int64_t agent) const;
  // Prediction p of agent i for m active features.
  float predict(int64_t agent, int64_t p, const int32_t* active) const;
  void clear_traces();

  // One transition per agent: active and next_active are (A x m), cumulant is (A) (shared by
  // the agent's predictions) or (A x P), kind is (A). Agents are independent, so the result is
  // the same for any threads/chunk. Throws InvalidArgument, changing nothing, on a wrong
  // length, an index outside [0, n) or a repeated index within a row.
  void update(std::span<const int32_t> active, std::span<const float> cumulant,
              std::span<const int32_t> next_active, std::span<const TdTransition> kind,
              const ParallelConfig& parallel = {});

 private:
  TdConfig config_;
  int64_t num_agents_;
  int64_t row_;                 // P x n floats per agent
  AlignedBuffer<float> theta_;  // (A x P x n)
  AlignedBuffer<float> trace_;  // (A x P x n)
  FeatureChecker checker_;
};

}  // namespace shoal
