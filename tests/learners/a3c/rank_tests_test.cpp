// Rank and survival statistics against documented or hand-derived values; each value's source
// or derivation is written beside it.
#include "learners/a3c/rank_tests.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace shoal::a3c {
namespace {

TEST(RankTests, QuantilesAreRsType7) {
  // R: quantile(c(1, 2, 3, 4, 10)) -> 2, 3, 4 (h = (n - 1) p: 1, 2, 3 exactly).
  const std::vector<double> x = {10, 1, 3, 2, 4};
  const auto q = quartiles(x);
  EXPECT_DOUBLE_EQ(q.q1, 2);
  EXPECT_DOUBLE_EQ(q.median, 3);
  EXPECT_DOUBLE_EQ(q.q3, 4);
  // n = 4: h = 3 * 0.25 = 0.75 -> 1 + 0.75 (2 - 1) = 1.75; median 2.5; q3 h = 2.25 -> 3.25.
  const std::vector<double> y = {4, 3, 2, 1};
  EXPECT_DOUBLE_EQ(quartiles(y).q1, 1.75);
  EXPECT_DOUBLE_EQ(quartiles(y).median, 2.5);
  EXPECT_DOUBLE_EQ(quartiles(y).q3, 3.25);
  EXPECT_THROW(quartiles(std::vector<double>{}), InvalidArgument);
}

TEST(RankTests, MedianIntervalFromOrderStatistics) {
  // n = 10: P(Bin(10, 1/2) <= 1) = 11/1024 <= 0.025 < P(<= 2) = 56/1024, so k = 2:
  // [x_(2), x_(9)] with coverage 1 - 22/1024 (Conover, "Practical Nonparametric Statistics").
  const std::vector<double> x = {10, 1, 9, 2, 8, 3, 7, 4, 6, 5};
  const auto m = median_interval(x);
  EXPECT_DOUBLE_EQ(m.low, 2);
  EXPECT_DOUBLE_EQ(m.high, 9);
  EXPECT_NEAR(m.coverage, 1 - 22.0 / 1024, 1e-15);
  // n = 5: even [min, max] covers only 1 - 2/32 = 0.9375.
  const std::vector<double> y = {5, 4, 3, 2, 1};
  EXPECT_DOUBLE_EQ(median_interval(y).low, 1);
  EXPECT_DOUBLE_EQ(median_interval(y).high, 5);
  EXPECT_NEAR(median_interval(y).coverage, 0.9375, 1e-15);
  // n = 20: P(<= 5) = 21700/2^20 = 0.0207 <= 0.025 < P(<= 6) = 0.0577: [x_(6), x_(15)].
  std::vector<double> z;
  for (int i = 1; i <= 20; ++i) z.push_back(i);
  EXPECT_DOUBLE_EQ(median_interval(z).low, 6);
  EXPECT_DOUBLE_EQ(median_interval(z).high, 15);
}

TEST(RankTests, MannWhitneyScipyDocumentedExample) {
  // scipy.stats.mannwhitneyu documentation, males vs females: U1 = 17, exact two-sided
  // p = 0.1111111111111111 (14 of the C(9, 4) = 126 orderings have U >= 17 or U <= 3), and
  // method="asymptotic" p = 0.11134688653314041 (mu = 10, var = 5*4*10/12, z = 6.5 / sqrt(var)).
  const std::vector<double> males = {19, 22, 16, 29, 24}, females = {20, 11, 17, 12};
  const auto r = mann_whitney_u(males, females);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.u, 17);
  EXPECT_NEAR(r.p_two_sided, 14.0 / 126.0, 1e-12);
  EXPECT_NEAR(r.z, 6.5 / std::sqrt(50.0 / 3.0), 1e-12);
  EXPECT_NEAR(std::erfc(r.z / std::sqrt(2.0)), 0.11134688653314041, 1e-12);
  // The other way round: U = 20 - 17 = 3, the same p.
  const auto s = mann_whitney_u(females, males);
  EXPECT_DOUBLE_EQ(s.u, 3);
  EXPECT_NEAR(s.p_two_sided, r.p_two_sided, 1e-15);
}

TEST(RankTests, MannWhitneyExtremesAndTies) {
  // Complete separation of 3 and 3: only 2 of C(6, 3) = 20 orderings are as extreme: p = 0.1.
  const std::vector<double> lo = {1, 2, 3}, hi = {4, 5, 6};
  EXPECT_NEAR(mann_whitney_u(hi, lo).p_two_sided, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(mann_whitney_u(hi, lo).u, 9);
  // 10 vs 10 separated: 2 / C(20, 10) = 2 / 184756.
  std::vector<double> a, b;
  for (int i = 0; i < 10; ++i) {
    a.push_back(i);
    b.push_back(100 + i);
  }
  EXPECT_NEAR(mann_whitney_u(a, b).p_two_sided, 2.0 / 184756.0, 1e-15);
  // Ties (two censored runs tied at a cap of 9): normal approximation with the tie correction.
  // a = {1, 2, 9}, b = {3, 9, 9}: pooled ranks 1, 2, 3 and 5, 5, 5 for the three 9s.
  // U_a = 0 + 0 + 2 (9 vs 3: 1, 9 vs 9, 9: 1/2 each); mu = 4.5; tie term t = 3:
  // 24 / (6 * 5) = 0.8; var = 9 / 12 * (7 - 0.8) = 4.65; z = -(2.5 - 0.5) / sqrt(4.65).
  const std::vector<double> ta = {1, 2, 9}, tb = {3, 9, 9};
  const auto t = mann_whitney_u(ta, tb);
  EXPECT_FALSE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 2);
  EXPECT_NEAR(t.z, -2.0 / std::sqrt(4.65), 1e-12);
  EXPECT_NEAR(t.p_two_sided, std::erfc(2.0 / std::sqrt(4.65) / std::sqrt(2.0)), 1e-12);
  EXPECT_THROW(mann_whitney_u(ta, std::vector<double>{}), InvalidArgument);
}

TEST(RankTests, MannWhitneyExactAgainstEnumeration) {
  // The exact p of U for 4 vs 5 against the count over all C(9, 4) = 126 splits of 1..9.
  const std::vector<double> a = {1, 5, 7, 9}, b = {2, 3, 4, 6, 8};
  const double u = mann_whitney_u(a, b).u;
  const double mu = 10;
  int extreme = 0, all = 0;
  for (int mask = 0; mask < 512; ++mask) {
    if (__builtin_popcount(mask) != 4) continue;
    ++all;
    double v = 0;
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j)
        if ((mask >> i & 1) && !(mask >> j & 1) && i > j) v += 1;
    extreme += std::abs(v - mu) >= std::abs(u - mu);
  }
  EXPECT_EQ(all, 126);
  EXPECT_NEAR(mann_whitney_u(a, b).p_two_sided, static_cast<double>(extreme) / all, 1e-12);
}

TEST(RankTests, GehanByHandAndItsPermutationVariance) {
  // a = {1, 3, 5+}, b = {2, 4+}. Pairs (a, b): (1,2) -1, (1,4+) -1, (3,2) +1, (3,4+) -1
  // (3 is an event at or below the censored 4), (5+,2) +1, (5+,4+) 0: w = -1.
  // Scores against the pooled sample: h(1) = -4, h(3) = 0, h(5+) = 3, h(2) = -2, h(4+) = 3;
  // sum h^2 = 38; var = 3 * 2 / (5 * 4) * 38 = 11.4.
  const std::vector<CensoredValue> a = {{1, false}, {3, false}, {5, true}},
                                   b = {{2, false}, {4, true}};
  const auto g = gehan_test(a, b);
  EXPECT_DOUBLE_EQ(g.w, -1);
  EXPECT_NEAR(g.variance, 11.4, 1e-12);
  EXPECT_NEAR(g.z, -1 / std::sqrt(11.4), 1e-12);
  // Mantel's variance is the variance of w over the 10 ways to split the pooled 5 into 3 + 2.
  const std::vector<CensoredValue> pooled = {a[0], a[1], a[2], b[0], b[1]};
  double sum = 0, sum2 = 0;
  int splits = 0;
  for (int mask = 0; mask < 32; ++mask) {
    if (__builtin_popcount(mask) != 3) continue;
    std::vector<CensoredValue> x, y;
    for (int i = 0; i < 5; ++i) (mask >> i & 1 ? x : y).push_back(pooled[i]);
    const double w = gehan_test(x, y).w;
    sum += w;
    sum2 += w * w;
    ++splits;
  }
  EXPECT_EQ(splits, 10);
  EXPECT_NEAR(sum / splits, 0, 1e-12);
  EXPECT_NEAR(sum2 / splits, g.variance, 1e-12);
}

TEST(RankTests, GehanWithoutCensoringIsMannWhitney) {
  // No censoring: w = #(a > b) - #(a < b) = 2 U - n_a n_b.
  const std::vector<double> x = {19, 22, 16, 29, 24}, y = {20, 11, 17, 12};
  std::vector<CensoredValue> cx, cy;
  for (double v : x) cx.push_back({v, false});
  for (double v : y) cy.push_back({v, false});
  EXPECT_DOUBLE_EQ(gehan_test(cx, cy).w, 2 * mann_whitney_u(x, y).u - 20);
}

TEST(RankTests, KaplanMeierMedian) {
  // {1, 2+, 3, 4, 5+}: S(1) = 4/5, then 3 at risk at 3: S = 0.8 * 2/3 = 0.533, then 2 at risk
  // at 4: S = 0.267 <= 0.5 -> 4 (R: survfit(Surv(c(1,2,3,4,5), c(1,0,1,1,0)) ~ 1) median 4).
  const std::vector<CensoredValue> x = {{5, true}, {3, false}, {1, false}, {4, false}, {2, true}};
  ASSERT_TRUE(kaplan_meier_median(x).has_value());
  EXPECT_DOUBLE_EQ(*kaplan_meier_median(x), 4);
  // No censoring: the ordinary median (S = 0.5 exactly between 2 and 3 -> the midpoint 2.5).
  const std::vector<CensoredValue> y = {{1, false}, {2, false}, {3, false}, {4, false}};
  EXPECT_DOUBLE_EQ(*kaplan_meier_median(y), 2.5);
  const std::vector<CensoredValue> z = {{1, false}, {2, false}, {3, false}};
  EXPECT_DOUBLE_EQ(*kaplan_meier_median(z), 2);
  // Censored at the cap past half the runs: S never falls to 0.5, the median is not reached.
  const std::vector<CensoredValue> c = {{1, false}, {9, true}, {9, true}};
  EXPECT_FALSE(kaplan_meier_median(c).has_value());
  // An event and a censoring at the same value: the censored run was still at risk (S(2) =
  // 2/3 with 3 at risk), not removed first (which would give 1/2).
  const std::vector<CensoredValue> d = {{2, false}, {2, true}, {7, false}};
  EXPECT_DOUBLE_EQ(*kaplan_meier_median(d), 7);
}

TEST(RankTests, CensoredOrder) {
  EXPECT_EQ(censored_order({3, false}, {2, false}), 1);
  EXPECT_EQ(censored_order({3, false}, {3, false}), 0);
  EXPECT_EQ(censored_order({3, false}, {3, true}), -1);  // 3+ survived past 3
  EXPECT_EQ(censored_order({4, true}, {3, false}), 1);
  EXPECT_EQ(censored_order({2, true}, {3, false}), 0);  // 2+ may lie either side of 3
  EXPECT_EQ(censored_order({5, true}, {5, true}), 0);
}

}  // namespace
}  // namespace shoal::a3c
