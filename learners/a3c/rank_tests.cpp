#include "learners/a3c/rank_tests.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace shoal::a3c {
namespace {

double normal_two_sided(double z) { return std::min(1.0, std::erfc(std::abs(z) / std::sqrt(2.0))); }

// counts[u] = number of orderings of m a's and n b's whose U (a's pairs above b's) is u: the
// recursion on the largest value, which is an a (adding n to U) or a b (adding nothing).
std::vector<double> u_distribution(int m, int n) {
  // table[i][j] over u, built up from (0, j) and (i, 0), which have the single value u = 0.
  std::vector<std::vector<std::vector<double>>> t(static_cast<std::size_t>(m + 1),
                                                  std::vector<std::vector<double>>(n + 1));
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j) {
      auto& c = t[i][j];
      c.assign(static_cast<std::size_t>(i * j + 1), 0.0);
      if (i == 0 || j == 0) {
        c[0] = 1;
        continue;
      }
      const auto& with_a = t[i - 1][j];  // the largest is an a: it beats all j b's
      for (std::size_t u = 0; u < with_a.size(); ++u)
        c[u + static_cast<std::size_t>(j)] += with_a[u];
      const auto& with_b = t[i][j - 1];
      for (std::size_t u = 0; u < with_b.size(); ++u) c[u] += with_b[u];
    }
  return t[m][n];
}

void check_nonempty(const char* what, std::size_t na, std::size_t nb) {
  if (na == 0 || nb == 0)
    throw InvalidArgument(std::string(what) + ": samples of " + std::to_string(na) + " and " +
                          std::to_string(nb) + " values; each needs at least 1");
}

}  // namespace

double quantile(std::span<const double> x, double p) {
  if (x.empty()) throw InvalidArgument("quantile: empty sample");
  if (!(p >= 0 && p <= 1))
    throw InvalidArgument("quantile: p = " + std::to_string(p) + " must be in [0, 1]");
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  const double h = (static_cast<double>(s.size()) - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (h - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

Quartiles quartiles(std::span<const double> x) {
  return {quantile(x, 0.25), quantile(x, 0.5), quantile(x, 0.75)};
}

MedianInterval median_interval(std::span<const double> x, double level) {
  if (x.empty()) throw InvalidArgument("median_interval: empty sample");
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  const std::size_t n = s.size();
  // cdf[j] = P(Bin(n, 1/2) <= j).
  std::vector<double> cdf(n + 1);
  double term = std::pow(0.5, static_cast<double>(n));
  cdf[0] = term;
  for (std::size_t j = 1; j <= n; ++j) {
    term *= static_cast<double>(n - j + 1) / static_cast<double>(j);
    cdf[j] = cdf[j - 1] + term;
  }
  const double alpha = 1 - level;
  std::size_t k = 1;
  while (k + 1 <= (n + 1) / 2 && cdf[k] <= alpha / 2) ++k;
  return {s[k - 1], s[n - k], 1 - 2 * cdf[k - 1]};
}

MannWhitneyResult mann_whitney_u(std::span<const double> a, std::span<const double> b) {
  check_nonempty("mann_whitney_u", a.size(), b.size());
  const double m = static_cast<double>(a.size()), n = static_cast<double>(b.size());
  // U by pairs (ties 1/2) and the tie groups of the pooled sample.
  MannWhitneyResult r;
  for (double x : a)
    for (double y : b) r.u += x > y ? 1.0 : (x == y ? 0.5 : 0.0);
  std::vector<double> pooled(a.begin(), a.end());
  pooled.insert(pooled.end(), b.begin(), b.end());
  std::sort(pooled.begin(), pooled.end());
  double tie_sum = 0;  // sum of t^3 - t over tie groups
  for (std::size_t i = 0; i < pooled.size();) {
    std::size_t j = i;
    while (j < pooled.size() && pooled[j] == pooled[i]) ++j;
    const double t = static_cast<double>(j - i);
    tie_sum += t * t * t - t;
    i = j;
  }
  const double total = m + n, mu = m * n / 2;
  const double var = m * n / 12 * ((total + 1) - tie_sum / (total * (total - 1)));
  const double big = std::max(r.u, m * n - r.u);
  // z of U, with the continuity correction towards the mean (never past it).
  const double dev = std::max(0.0, std::abs(r.u - mu) - 0.5);
  r.z = var > 0 ? std::copysign(dev / std::sqrt(var), r.u - mu) : 0.0;
  if (tie_sum == 0 && a.size() + b.size() <= static_cast<std::size_t>(kExactMannWhitneyMax)) {
    // Two-sided: twice the upper tail at the larger of U and m n - U.
    const auto counts = u_distribution(static_cast<int>(a.size()), static_cast<int>(b.size()));
    double all = 0, tail = 0;
    for (std::size_t u = 0; u < counts.size(); ++u) {
      all += counts[u];
      if (static_cast<double>(u) >= big) tail += counts[u];
    }
    r.p_two_sided = std::min(1.0, 2 * tail / all);
    r.exact = true;
  } else {
    r.p_two_sided = var > 0 ? normal_two_sided(r.z) : 1.0;
  }
  return r;
}

int censored_order(const CensoredValue& a, const CensoredValue& b) {
  // a < b is certain when a is an event and b lies beyond it: b an event above it, or censored
  // at or above it (a censored value survived past its time).
  const auto below = [](const CensoredValue& x, const CensoredValue& y) {
    return !x.censored && (y.censored ? x.value <= y.value : x.value < y.value);
  };
  if (below(b, a)) return 1;
  if (below(a, b)) return -1;
  return 0;
}

GehanResult gehan_test(std::span<const CensoredValue> a, std::span<const CensoredValue> b) {
  check_nonempty("gehan_test", a.size(), b.size());
  GehanResult r;
  for (const auto& x : a)
    for (const auto& y : b) r.w += censored_order(x, y);
  // Mantel's permutation variance: n_a n_b / (N (N - 1)) * sum_k h_k^2, h_k the score of
  // observation k against the whole pooled sample.
  std::vector<CensoredValue> pooled(a.begin(), a.end());
  pooled.insert(pooled.end(), b.begin(), b.end());
  const double total = static_cast<double>(pooled.size());
  double sum_h2 = 0;
  for (const auto& x : pooled) {
    double h = 0;
    for (const auto& y : pooled) h += censored_order(x, y);
    sum_h2 += h * h;
  }
  r.variance = total > 1 ? static_cast<double>(a.size()) * static_cast<double>(b.size()) /
                               (total * (total - 1)) * sum_h2
                         : 0.0;
  r.z = r.variance > 0 ? r.w / std::sqrt(r.variance) : 0.0;
  r.p_two_sided = r.variance > 0 ? normal_two_sided(r.z) : 1.0;
  return r;
}

std::optional<double> kaplan_meier_median(std::span<const CensoredValue> x) {
  if (x.empty()) throw InvalidArgument("kaplan_meier_median: empty sample");
  std::vector<CensoredValue> s(x.begin(), x.end());
  // Events before censorings at the same value: a value censored at t survived past t.
  std::sort(s.begin(), s.end(), [](const CensoredValue& p, const CensoredValue& q) {
    return p.value != q.value ? p.value < q.value : (!p.censored && q.censored);
  });
  double surv = 1;
  std::size_t at_risk = s.size();
  std::vector<std::pair<double, double>> steps;  // (event value, survival after it)
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i, events = 0;
    while (j < s.size() && s[j].value == s[i].value) events += s[j++].censored ? 0 : 1;
    if (events > 0) {
      surv *= 1.0 - static_cast<double>(events) / static_cast<double>(at_risk);
      steps.emplace_back(s[i].value, surv);
    }
    at_risk -= j - i;
    i = j;
  }
  constexpr double kTol = 1e-12;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (steps[k].second > 0.5 + kTol) continue;
    // Flat at exactly 0.5 until the next event: the midpoint (no next event: the value itself).
    if (std::abs(steps[k].second - 0.5) <= kTol && k + 1 < steps.size())
      return (steps[k].first + steps[k + 1].first) / 2;
    return steps[k].first;
  }
  return std::nullopt;
}

}  // namespace shoal::a3c
