#include "core/summary.h"

#include <cmath>

#include "core/student_t.h"

namespace shoal {

Summary summarize(std::span<const double> values) {
  Summary s;
  s.n = static_cast<int64_t>(values.size());
  if (s.n == 0) return s;
  // Two passes: the mean, then squared deviations from it.
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) return s;
  double sq = 0;
  for (double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(s.n - 1));
  s.ci95 = student_t_quantile(0.975, static_cast<double>(s.n - 1)) * s.std /
           std::sqrt(static_cast<double>(s.n));
  return s;
}

}  // namespace shoal
