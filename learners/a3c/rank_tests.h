#pragma once
// Rank and survival statistics for steps-to-convergence samples, which are heavy-tailed and
// right-censored (a run that does not converge within its cap is known only to need more):
// quartiles, the Mann-Whitney U test, Gehan's generalized Wilcoxon test for censored samples and
// the Kaplan-Meier median. Means, standard deviations, t intervals and Welch's test are in
// stats.h.

#include <optional>
#include <span>
#include <vector>

namespace shoal::a3c {

// Median and quartiles by linear interpolation between order statistics (Hyndman and Fan's
// type 7: R's quantile() default and numpy's "linear"). InvalidArgument on an empty sample.
struct Quartiles {
  double q1 = 0, median = 0, q3 = 0;
};
Quartiles quartiles(std::span<const double> x);
double quantile(std::span<const double> x, double p);

// A distribution-free confidence interval of the median: [x_(k), x_(n+1-k)] (order statistics,
// 1-based) with the largest k whose binomial tail P(Bin(n, 1/2) <= k - 1) is at most
// (1 - level) / 2; `coverage` is the interval's exact coverage, 1 - 2 P(Bin(n, 1/2) <= k - 1).
// Below n = 6 no k qualifies at level 0.95: the interval is [min, max] with its coverage
// (n = 5: 0.9375). Values censored at a common cap above every other value may enter it as the
// cap (an upper end at the cap then reads "at least"). InvalidArgument on an empty sample.
struct MedianInterval {
  double low = 0, high = 0, coverage = 0;
};
MedianInterval median_interval(std::span<const double> x, double level = 0.95);

// Mann-Whitney U test of samples a and b (two-sided). `u` is a's statistic: the pairs (a_i,
// b_j) with a_i > b_j, ties counting 1/2 (u = rank sum of a - n_a (n_a + 1) / 2, mid-ranks).
// Exact (the permutation distribution of U, counted by recursion) when there are no ties and
// n_a + n_b <= kExactMannWhitneyMax; otherwise the normal approximation with the tie-corrected
// variance and a continuity correction of 1/2, as scipy.stats.mannwhitneyu (method "auto",
// use_continuity=True). Each sample needs at least one value.
inline constexpr int kExactMannWhitneyMax = 40;
struct MannWhitneyResult {
  double u = 0;
  double p_two_sided = 1;
  double z = 0;  // the normal approximation's z (also reported when the p value is exact)
  bool exact = false;
};
MannWhitneyResult mann_whitney_u(std::span<const double> a, std::span<const double> b);

// A right-censored observation: `value` observed (an event) or, censored, known only to exceed
// `value`.
struct CensoredValue {
  double value = 0;
  bool censored = false;
};

// Gehan's generalized Wilcoxon test (Gehan 1965, "A generalized Wilcoxon test for comparing
// arbitrarily singly-censored samples") with Mantel's permutation variance. `w` = sum over pairs
// (a_i, b_j) of +1 where a_i is certainly larger, -1 where certainly smaller, 0 where the
// censoring leaves it open (or the two are equal events). z = w / sqrt(var), two-sided normal p.
// Without censoring w = 2 U - n_a n_b (U of mann_whitney_u).
struct GehanResult {
  double w = 0, variance = 0, z = 0, p_two_sided = 1;
};
GehanResult gehan_test(std::span<const CensoredValue> a, std::span<const CensoredValue> b);

// The Kaplan-Meier estimate's median: the smallest value at which the survival curve falls to
// 0.5 or below; where the curve is exactly 0.5 over an interval, the midpoint of that interval
// (as R's survfit prints it; without censoring this is the ordinary median). nullopt when the
// curve stays above 0.5 (too many censored values: the median is only known to exceed the
// largest value).
std::optional<double> kaplan_meier_median(std::span<const CensoredValue> x);

// The pair's certain order: +1 when a > b is certain, -1 when a < b is, 0 when open.
int censored_order(const CensoredValue& a, const CensoredValue& b);

}  // namespace shoal::a3c
