#include "core/student_t.h"

#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <string>

#include "core/error.h"

namespace shoal {

// The domains are checked here, so that a bad argument is an InvalidArgument naming it rather
// than Boost's std::domain_error.

double incomplete_beta(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0 && x <= 1))
    throw InvalidArgument("incomplete_beta(a=" + std::to_string(a) + ", b=" + std::to_string(b) +
                          ", x=" + std::to_string(x) + "): need a, b > 0 and x in [0, 1]");
  return boost::math::ibeta(a, b, x);
}

double student_t_cdf(double t, double df) {
  if (!(df > 0))
    throw InvalidArgument("student_t_cdf: df = " + std::to_string(df) + " must be > 0");
  return boost::math::cdf(boost::math::students_t(df), t);
}

double student_t_quantile(double p, double df) {
  if (!(p > 0 && p < 1) || !(df > 0))
    throw InvalidArgument("student_t_quantile(p=" + std::to_string(p) +
                          ", df=" + std::to_string(df) + "): need p in (0, 1) and df > 0");
  return boost::math::quantile(boost::math::students_t(df), p);
}

}  // namespace shoal
