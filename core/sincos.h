#pragma once
// sin and cos of one double in plain arithmetic, so that a loop calling it vectorises and gives
// the same bits in its vector body and its scalar remainder (libm's scalar and vector entry
// points differ in the last bits, which would make results depend on chunk sizes).
//
// Range reduction by pi/2 in two parts (Cody-Waite), then Taylor series to degree 17/18 on
// |r| <= pi/4: within 2 ulp of libm for |x| up to about 1e5; larger inputs (up to 2^50) give
// inaccurate but finite results.

#include <cmath>

namespace shoal {

struct SinCos {
  double sin, cos;
};

inline SinCos sincos_poly(double x) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPiOver2Hi = 1.57079632673412561417;      // first 33 bits of pi/2
  constexpr double kPiOver2Lo = 6.07710050650619224932e-11;  // pi/2 - kPiOver2Hi
  // Round to nearest by the 1.5 * 2^52 trick: plain adds, which gcc vectorises (it does not
  // vectorise std::floor or std::nearbyint without -fno-trapping-math).
  constexpr double kRound = 0x1.8p52;
  const double k = (x * kTwoOverPi + kRound) - kRound;
  const double r = (x - k * kPiOver2Hi) - k * kPiOver2Lo;
  const double r2 = r * r;

  // Horner forms of the Taylor series of sin(r) / r and cos(r).
  double ps = 1.0 / 355687428096000.0;  // 1/17!
  ps = ps * r2 - 1.0 / 1307674368000.0;
  ps = ps * r2 + 1.0 / 6227020800.0;
  ps = ps * r2 - 1.0 / 39916800.0;
  ps = ps * r2 + 1.0 / 362880.0;
  ps = ps * r2 - 1.0 / 5040.0;
  ps = ps * r2 + 1.0 / 120.0;
  ps = ps * r2 - 1.0 / 6.0;
  const double s = r + r * r2 * ps;
  double pc = 1.0 / 6402373705728000.0;  // 1/18!
  pc = pc * r2 - 1.0 / 20922789888000.0;
  pc = pc * r2 + 1.0 / 87178291200.0;
  pc = pc * r2 - 1.0 / 479001600.0;
  pc = pc * r2 + 1.0 / 3628800.0;
  pc = pc * r2 - 1.0 / 40320.0;
  pc = pc * r2 + 1.0 / 720.0;
  pc = pc * r2 - 1.0 / 24.0;
  pc = pc * r2 + 0.5;
  const double c = 1.0 - r2 * pc;

  // Quadrant q = k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s). Branch-free selects
  // on doubles (integer quadrant arithmetic keeps gcc from vectorising the caller's loop).
  const double m = k - 4.0 * ((k * 0.25 + kRound) - kRound);  // in {-2, ..., 2}
  const double q = m < 0.0 ? m + 4.0 : m;
  const bool odd = q == 1.0 || q == 3.0;
  const double sin_abs = odd ? c : s;
  const double cos_abs = odd ? s : c;
  return {q >= 2.0 ? -sin_abs : sin_abs, (q == 1.0 || q == 2.0) ? -cos_abs : cos_abs};
}

}  // namespace shoal
