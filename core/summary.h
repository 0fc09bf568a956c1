#pragma once
// The one summary of a sample that every report uses: n, mean, sample standard deviation and the
// 95 % Student-t interval of the mean.

#include <cstdint>
#include <limits>
#include <span>

namespace shoal {

// Undefined values are NaN: everything but n for an empty sample, the spread and the interval
// for a single value (one value says nothing about spread).
struct Summary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int64_t n = 0;
  double mean = kNaN;
  double std = kNaN;   // sample standard deviation (n - 1)
  double ci95 = kNaN;  // half-width of the 95 % t interval of the mean
  double ci_low() const { return mean - ci95; }
  double ci_high() const { return mean + ci95; }
};

Summary summarize(std::span<const double> values);

}  // namespace shoal
