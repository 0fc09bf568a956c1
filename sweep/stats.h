#pragma once
// Statistics of a sweep's aggregate: Student's t distribution and per-metric summaries.

#include <cstdint>
#include <vector>

namespace shoal::sweep {

// Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1] (continued fraction,
// modified Lentz). InvalidArgument outside the domain.
double incomplete_beta(double a, double b, double x);

// CDF of Student's t with `df` > 0 degrees of freedom.
double student_t_cdf(double t, double df);

// The p-quantile of Student's t, p in (0, 1), df > 0: the t with student_t_cdf(t, df) = p,
// to about 1e-12 relative. InvalidArgument outside the domain.
double student_t_quantile(double p, double df);

// n, mean, sample standard deviation and the half-width of the two-sided 95% confidence
// interval of the mean, t(0.975, n - 1) * std / sqrt(n). std and ci95 are NaN for n < 2.
struct Summary {
  int64_t n = 0;
  double mean = 0, std = 0, ci95 = 0;
};
Summary summarize(const std::vector<double>& values);

}  // namespace shoal::sweep
