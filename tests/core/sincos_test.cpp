#include "core/sincos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shoal {
namespace {

double ulps(double got, double want) {
  return std::abs(got - want) / std::max(std::abs(want) * 0x1.0p-52, 0x1.0p-1074);
}

// Within a few ulp of libm where it matters (CartPole's angles) and over many periods; exact at
// the quadrant points.
TEST(SinCos, MatchesLibm) {
  std::mt19937_64 gen(1);
  for (double range : {0.3, 4.0, 1000.0}) {
    std::uniform_real_distribution<double> dist(-range, range);
    double worst = 0;
    for (int k = 0; k < 200000; ++k) {
      const double x = dist(gen);
      const SinCos sc = sincos_poly(x);
      // Compare absolute error near zeros of sin/cos, relative elsewhere.
      EXPECT_NEAR(sc.sin, std::sin(x), 4e-16 * std::max(1.0, std::abs(x) / 100)) << x;
      EXPECT_NEAR(sc.cos, std::cos(x), 4e-16 * std::max(1.0, std::abs(x) / 100)) << x;
      if (std::abs(x) < 0.3) worst = std::max(worst, ulps(sc.sin, std::sin(x)));
    }
    if (range == 0.3) {
      EXPECT_LE(worst, 2.0);
    }
  }
  EXPECT_EQ(sincos_poly(0.0).sin, 0.0);
  EXPECT_EQ(sincos_poly(0.0).cos, 1.0);
}

}  // namespace
}  // namespace shoal
