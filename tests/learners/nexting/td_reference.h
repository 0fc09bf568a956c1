#pragma once
// A plain scalar TD(lambda) learner over sparse binary features, written straight from the
// update equations of docs/nexting.md ("The update") with one loop per step of the recipe. The
// batched kernels must match it bit for bit.

#include <cstdint>
#include <vector>

#include "learners/nexting/td_lambda.h"

namespace shoal::testing {

struct ReferenceTd {
  int64_t n = 0;
  std::vector<float> gamma;
  float lambda = 0, alpha = 0;
  TraceKind trace_kind = TraceKind::Accumulating;
  std::vector<float> theta, trace;  // (P x n)

  ReferenceTd(int64_t num_features, std::vector<float> gammas, float lam, float step,
              TraceKind kind);
  // cumulant[p] for each prediction.
  void update(const std::vector<int32_t>& active, const std::vector<float>& cumulant,
              const std::vector<int32_t>& next_active, TdTransition kind);
};

}  // namespace shoal::testing
