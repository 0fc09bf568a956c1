#pragma once
// Small-sample statistics for the curriculum experiment: mean, standard deviation, Student-t
// confidence intervals and Welch's unequal-variance t-test.

#include <span>

namespace shoal::a3c {

struct Summary {
  double mean = 0, std = 0;        // sample standard deviation (n - 1)
  double ci_low = 0, ci_high = 0;  // 95% Student-t interval of the mean
  int n = 0;
};
Summary summarize(std::span<const double> x);

struct WelchResult {
  double t = 0, df = 0, p_two_sided = 1;
  double diff = 0, ci_low = 0, ci_high = 0;  // mean(a) - mean(b) and its 95% interval
};
// Welch's t-test of mean(a) == mean(b); each sample needs n >= 2.
WelchResult welch_t_test(std::span<const double> a, std::span<const double> b);

// Student-t distribution: P(T <= t) with df degrees of freedom, and its inverse.
double student_t_cdf(double t, double df);
double student_t_quantile(double p, double df);
// Regularized incomplete beta function I_x(a, b).
double incomplete_beta(double a, double b, double x);

}  // namespace shoal::a3c
