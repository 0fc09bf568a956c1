#include "learners/a3c/stats.h"

#include <cmath>
#include <string>

#include "kernels/error.h"
#include "kernels/student_t.h"

namespace shoal::a3c {
Summary summarize(std::span<const double> x) {
  Summary s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  for (double v : x) s.mean += v;
  s.mean /= s.n;
  if (s.n < 2) {
    s.ci_low = s.ci_high = s.mean;
    return s;
  }
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / (s.n - 1));
  const double half = student_t_quantile(0.975, s.n - 1) * s.std / std::sqrt(s.n);
  s.ci_low = s.mean - half;
  s.ci_high = s.mean + half;
  return s;
}

WelchResult welch_t_test(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2)
    throw InvalidArgument("welch_t_test: samples of " + std::to_string(a.size()) + " and " +
                          std::to_string(b.size()) + " values; each needs at least 2");
  const Summary sa = summarize(a), sb = summarize(b);
  const double va = sa.std * sa.std / sa.n, vb = sb.std * sb.std / sb.n;
  WelchResult r;
  r.diff = sa.mean - sb.mean;
  const double se = std::sqrt(va + vb);
  if (se == 0) {
    r.t = r.diff == 0 ? 0 : (r.diff > 0 ? INFINITY : -INFINITY);
    r.df = sa.n + sb.n - 2;
    r.p_two_sided = r.diff == 0 ? 1 : 0;
    r.ci_low = r.ci_high = r.diff;
    return r;
  }
  r.t = r.diff / se;
  r.df = (va + vb) * (va + vb) / (va * va / (sa.n - 1) + vb * vb / (sb.n - 1));
  r.p_two_sided = 2 * (1 - student_t_cdf(std::abs(r.t), r.df));
  const double half = student_t_quantile(0.975, r.df) * se;
  r.ci_low = r.diff - half;
  r.ci_high = r.diff + half;
  return r;
}

}  // namespace shoal::a3c
