#include "learners/nn/grad_check.h"

#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace shoal::nn {

GradCheckResult check_gradients(std::span<float> values, std::span<const float> analytic,
                                const std::function<double()>& loss, std::int64_t samples,
                                float eps, double floor, std::uint64_t seed) {
  if (values.size() != analytic.size()) {
    throw InvalidArgument("check_gradients: " + std::to_string(values.size()) + " values but " +
                          std::to_string(analytic.size()) + " analytic gradients");
  }
  const auto n = static_cast<std::int64_t>(values.size());
  const bool all = samples >= n;
  GradCheckResult result;
  CounterRng rng(seed, 0, 0, RngStream::Bench);
  for (std::int64_t k = 0; k < (all ? n : samples); ++k) {
    const std::int64_t i =
        all ? k : static_cast<std::int64_t>(rng.uniform_int(static_cast<std::uint32_t>(n)));
    // Central difference; the perturbed value is restored exactly.
    const float saved = values[i];
    values[i] = saved + eps;
    const double up = loss();
    values[i] = saved - eps;
    const double down = loss();
    values[i] = saved;
    const double numeric = (up - down) / (2.0 * static_cast<double>(eps));
    const double a = analytic[i];
    const double error = std::abs(a - numeric) / std::max(std::abs(a) + std::abs(numeric), floor);
    ++result.checked;
    if (a == 0.0)
      result.max_numeric_at_zero = std::max(result.max_numeric_at_zero, std::abs(numeric));
    if (error > result.max_error || result.worst_index < 0) {
      result.max_error = error;
      result.worst_index = i;
    }
  }
  return result;
}

}  // namespace shoal::nn
