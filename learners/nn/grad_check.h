#pragma once
// Finite-difference gradient checking, for the tests of every layer and of composite models.

#include <cstdint>
#include <functional>
#include <span>

namespace shoal::nn {

struct GradCheckResult {
  double max_error = 0;  // max over checked indices of |analytic - numeric| / scale
  std::int64_t worst_index = -1;
  std::int64_t checked = 0;
  // The largest |numeric| among checked indices whose analytic gradient is exactly 0: a missing
  // gradient that the floor would let pass when it is small (an error of |numeric| / floor).
  double max_numeric_at_zero = 0;
};

// Compares `analytic` (d loss / d values) with central differences (loss(v + eps) - loss(v -
// eps)) / 2 eps at `samples` indices drawn from a fixed seed (all indices when samples >= size).
// The error of an index is |a - n| / max(|a| + |n|, floor): relative for large gradients,
// absolute (scaled by 1/floor) near zero. `values` is perturbed and restored in place; `loss`
// must read it and return the loss in double.
GradCheckResult check_gradients(std::span<float> values, std::span<const float> analytic,
                                const std::function<double()>& loss, std::int64_t samples,
                                float eps = 1e-3f, double floor = 1e-2, std::uint64_t seed = 7);

}  // namespace shoal::nn
