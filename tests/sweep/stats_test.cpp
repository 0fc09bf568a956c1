// Student's t quantiles and summaries against published table values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/student_t.h"
#include "core/summary.h"

namespace shoal::sweep {
namespace {

TEST(SweepStats, TQuantileMatchesTables) {
  // Two-sided 95% critical values t(0.975, df) (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.2).
  const std::pair<double, double> table[] = {{1, 12.7062047361747},  {2, 4.30265272974946},
                                             {3, 3.18244630528371},  {4, 2.77644510519779},
                                             {5, 2.57058183661474},  {9, 2.26215716279820},
                                             {10, 2.22813885198627}, {29, 2.04522964213270},
                                             {30, 2.04227245630124}, {100, 1.98397151852355}};
  for (auto [df, t] : table) EXPECT_NEAR(student_t_quantile(0.975, df), t, 1e-9 * t) << df;
  // Other levels: t(0.995, 4), t(0.9, 1) = tan(0.4 pi), t(0.75, 2) = 1/sqrt(2) * ... closed form.
  EXPECT_NEAR(student_t_quantile(0.995, 4), 4.60409487134999, 1e-9);
  EXPECT_NEAR(student_t_quantile(0.9, 1), std::tan(0.4 * M_PI), 1e-9);
  // df = 2 has the closed form t = (2p - 1) sqrt(2 / (1 - (2p - 1)^2)).
  for (double p : {0.6, 0.8, 0.99}) {
    const double q = 2 * p - 1;
    EXPECT_NEAR(student_t_quantile(p, 2), q * std::sqrt(2 / (1 - q * q)), 1e-9) << p;
  }
  // Symmetry, the median, and the normal limit (1.959964) for a large df.
  EXPECT_DOUBLE_EQ(student_t_quantile(0.025, 7), -student_t_quantile(0.975, 7));
  EXPECT_EQ(student_t_quantile(0.5, 3), 0.0);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.95996398454005, 1e-6);
}

TEST(SweepStats, CdfInvertsQuantile) {
  for (double df : {1.0, 2.5, 8.0, 60.0})
    for (double p : {0.01, 0.3, 0.7, 0.975, 0.9999})
      EXPECT_NEAR(student_t_cdf(student_t_quantile(p, df), df), p, 1e-12) << df << " " << p;
}

TEST(SweepStats, IncompleteBetaKnownValues) {
  // I_x(1, 1) = x; I_x(a, 1) = x^a; I_x(2, 3) = 6x^2 - 8x^3 + 3x^4.
  EXPECT_NEAR(incomplete_beta(1, 1, 0.3), 0.3, 1e-14);
  EXPECT_NEAR(incomplete_beta(2.5, 1, 0.6), std::pow(0.6, 2.5), 1e-14);
  const double x = 0.7;
  EXPECT_NEAR(incomplete_beta(2, 3, x), 6 * x * x - 8 * x * x * x + 3 * x * x * x * x, 1e-14);
  EXPECT_THROW(incomplete_beta(0, 1, 0.5), InvalidArgument);
  EXPECT_THROW(student_t_quantile(1.0, 3), InvalidArgument);
  EXPECT_THROW(student_t_quantile(0.5, 0), InvalidArgument);
}

TEST(SweepStats, SummarizeMeanStdCi) {
  const std::vector<double> sample = {2, 4, 4, 4, 5, 5, 7, 9}, single = {3}, none;
  const Summary s = summarize(sample);
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7), 1e-12);
  EXPECT_NEAR(s.ci95, 2.36462425159278 * std::sqrt(32.0 / 7) / std::sqrt(8.0), 1e-9);
  EXPECT_NEAR(s.ci_high() - s.ci_low(), 2 * s.ci95, 1e-12);
  // One value has a mean and no spread; none has nothing (one rule for every report).
  const Summary one = summarize(single);
  EXPECT_EQ(one.mean, 3);
  EXPECT_TRUE(std::isnan(one.std) && std::isnan(one.ci95));
  const Summary empty = summarize(none);
  EXPECT_EQ(empty.n, 0);
  EXPECT_TRUE(std::isnan(empty.mean) && std::isnan(empty.std));
}

}  // namespace
}  // namespace shoal::sweep
