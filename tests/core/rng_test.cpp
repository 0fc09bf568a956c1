#include "core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace shoal {
namespace {

TEST(CounterRng, IsAPureFunctionOfItsCounters) {
  CounterRng a(7, 3, 11), b(7, 3, 11);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(a.next4(), b.next4());
}

TEST(CounterRng, EachCounterChangesTheStream) {
  const auto base = CounterRng(7, 3, 11).next4();
  EXPECT_NE(CounterRng(8, 3, 11).next4(), base);
  EXPECT_NE(CounterRng(7, 4, 11).next4(), base);
  EXPECT_NE(CounterRng(7, 3, 12).next4(), base);
  EXPECT_NE(CounterRng(7, 3, 11, RngStream::Policy).next4(), base);
  EXPECT_NE(CounterRng(7ull | (1ull << 40), 3, 11).next4(), base);  // high seed bits count
  CounterRng c(7, 3, 11);
  c.next4();
  EXPECT_NE(c.next4(), base);
}

// uniform_int stays in range and is close to uniform (chi-square, 9 dof, p ~ 1e-6 bound).
TEST(CounterRng, UniformIntIsUniform) {
  constexpr int kBins = 10, kDraws = 100000;
  std::vector<int> count(kBins);
  for (int i = 0; i < kDraws; ++i) {
    CounterRng rng(123, 0, static_cast<uint32_t>(i));
    const auto v = rng.uniform_int(kBins);
    ASSERT_LT(v, static_cast<uint32_t>(kBins));
    ++count[v];
  }
  double chi2 = 0;
  for (int c : count) chi2 += std::pow(c - kDraws / kBins, 2) / (kDraws / kBins);
  EXPECT_LT(chi2, 45.0);
}

TEST(CounterRng, UniformFloatInUnitInterval) {
  CounterRng rng(1, 2, 3);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const float u = rng.uniform_float();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.02);
}

}  // namespace
}  // namespace shoal
