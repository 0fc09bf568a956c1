#pragma once
// Configuration of a multi-timescale TD(lambda) learner: one discount per prediction, shared
// lambda, step size, trace kind and feature count.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learners/nexting/td_lambda.h"

namespace shoal {

struct TdConfig {
  std::vector<float> gammas{0.0f, 0.2f, 0.5f, 0.8f, 0.9f, 0.975f};  // (P) one per prediction
  float lambda = 0.9f;
  float alpha = 0.1f;
  TraceKind trace = TraceKind::Accumulating;
  int64_t num_features = 0;  // n: weights per prediction
  int32_t num_active = 1;    // m: active features per transition (1 = one-hot / tabular)

  int64_t num_predictions() const { return static_cast<int64_t>(gammas.size()); }
  TdLambdaParams params() const { return {lambda, alpha, trace}; }
};

// Throws ConfigError naming the bad value and the valid range: gamma outside [0, 1), lambda
// outside [0, 1], alpha not > 0 (or not finite), no predictions, num_features < 1, num_active
// outside [1, num_features].
void validate(const TdConfig& config);

// Reads {"gammas": [...], "lambda": x, "alpha": x, "trace": "accumulating"|"replacing"} over the
// defaults of `base`; unknown keys are errors. num_features/num_active come from the caller.
TdConfig td_config_from_json(const nlohmann::json& j, TdConfig base);

const char* to_string(TraceKind kind);

}  // namespace shoal
