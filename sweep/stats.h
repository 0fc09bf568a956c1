#pragma once
// Statistics of a sweep's aggregate: per-metric summaries (Student's t is in kernels/student_t.h).

#include <cstdint>
#include <vector>

#include "kernels/student_t.h"

namespace shoal::sweep {

// n, mean, sample standard deviation and the half-width of the two-sided 95% confidence
// interval of the mean, t(0.975, n - 1) * std / sqrt(n). std and ci95 are NaN for n < 2.
struct Summary {
  int64_t n = 0;
  double mean = 0, std = 0, ci95 = 0;
};
Summary summarize(const std::vector<double>& values);

}  // namespace shoal::sweep
