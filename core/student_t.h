#pragma once
// Student's t distribution, for confidence intervals and t-tests of results over seeds (the
// sweep aggregates and the A3C curriculum statistics).

namespace shoal {

// Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1] (Boost.Math's ibeta).
// InvalidArgument outside the domain.
double incomplete_beta(double a, double b, double x);

// CDF of Student's t with `df` > 0 degrees of freedom (Boost.Math's students_t).
double student_t_cdf(double t, double df);

// The p-quantile of Student's t, p in (0, 1), df > 0: the t with student_t_cdf(t, df) = p,
// to Boost.Math's double precision. InvalidArgument outside the domain.
double student_t_quantile(double p, double df);

}  // namespace shoal
