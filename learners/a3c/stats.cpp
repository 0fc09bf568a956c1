#include "learners/a3c/stats.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/student_t.h"

namespace shoal::a3c {
WelchResult welch_t_test(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2)
    throw InvalidArgument("welch_t_test: samples of " + std::to_string(a.size()) + " and " +
                          std::to_string(b.size()) + " values; each needs at least 2");
  const Summary sa = summarize(a), sb = summarize(b);
  const double va = sa.std * sa.std / static_cast<double>(sa.n);
  const double vb = sb.std * sb.std / static_cast<double>(sb.n);
  WelchResult r;
  r.diff = sa.mean - sb.mean;
  const double se = std::sqrt(va + vb);
  if (se == 0) {
    r.t = r.diff == 0 ? 0 : (r.diff > 0 ? INFINITY : -INFINITY);
    r.df = static_cast<double>(sa.n + sb.n - 2);
    r.p_two_sided = r.diff == 0 ? 1 : 0;
    r.ci_low = r.ci_high = r.diff;
    return r;
  }
  r.t = r.diff / se;
  r.df = (va + vb) * (va + vb) /
         (va * va / static_cast<double>(sa.n - 1) + vb * vb / static_cast<double>(sb.n - 1));
  r.p_two_sided = 2 * (1 - student_t_cdf(std::abs(r.t), r.df));
  const double half = student_t_quantile(0.975, r.df) * se;
  r.ci_low = r.diff - half;
  r.ci_high = r.diff + half;
  return r;
}

}  // namespace shoal::a3c
