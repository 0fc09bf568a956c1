#include "sweep/stats.h"

#include <cmath>
#include <limits>
#include <string>

#include "kernels/error.h"
#include "kernels/student_t.h"

namespace shoal::sweep {

Summary summarize(const std::vector<double>& values) {
  Summary s;
  s.n = static_cast<int64_t>(values.size());
  if (s.n == 0) {
    s.mean = s.std = s.ci95 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  // Two passes: the mean, then squared deviations from it.
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n < 2) {
    s.std = s.ci95 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double sq = 0;
  for (double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(sq / (s.n - 1));
  s.ci95 = student_t_quantile(0.975, static_cast<double>(s.n - 1)) * s.std / std::sqrt(s.n);
  return s;
}

}  // namespace shoal::sweep
