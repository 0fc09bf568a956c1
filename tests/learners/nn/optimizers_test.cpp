// Adam, RMSProp and clipping against their update formulas; the shared (Hogwild) variants
// against the plain ones.

#include "learners/nn/optimizers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "core/error.h"

namespace shoal::nn {
namespace {

TEST(Adam, TwoStepsFollowTheFormula) {
  Adam adam(2, {.lr = 0.1f});
  std::vector<float> p{1.0f, -1.0f};
  const std::vector<float> g1{0.5f, -2.0f}, g2{0.1f, 1.0f};
  adam.step(p, g1);
  adam.step(p, g2);
  for (int i = 0; i < 2; ++i) {
    double m = 0, v = 0, x = i == 0 ? 1.0 : -1.0;
    for (int t = 1; t <= 2; ++t) {
      const double g = t == 1 ? g1[i] : g2[i];
      m = 0.9 * m + 0.1 * g;
      v = 0.999 * v + 0.001 * g * g;
      const double lr_t = 0.1 * std::sqrt(1 - std::pow(0.999, t)) / (1 - std::pow(0.9, t));
      x -= lr_t * m / (std::sqrt(v) + 1e-8);
    }
    EXPECT_NEAR(p[i], x, 1e-6);
  }
  EXPECT_EQ(adam.steps(), 2);
}

TEST(Adam, SharedStepEqualsPlainStepOnOneThread) {
  Adam a(3, {}), b(3, {});
  std::vector<float> pa{1, 2, 3}, pb{1, 2, 3};
  const std::vector<float> g{0.3f, -0.2f, 0.0f};
  for (int k = 0; k < 3; ++k) {
    a.step(pa, g);
    b.step_shared(pb.data(), g);
  }
  EXPECT_EQ(pa, pb);
}

TEST(Adam, ConcurrentSharedStepsAreRaceFree) {
  // Two threads, each with its own Adam, update one shared array (run under TSan by the tsan
  // preset). Every step moves each parameter down, so the result is below the start.
  std::vector<float> shared(1000, 1.0f);
  auto worker = [&] {
    Adam adam(1000, {.lr = 1e-3f});
    std::vector<float> local(1000), g(1000, 1.0f);
    for (int k = 0; k < 20; ++k) {
      load_shared(shared.data(), local);
      adam.step_shared(shared.data(), g);
    }
  };
  std::thread t1(worker), t2(worker);
  t1.join();
  t2.join();
  for (float x : shared) EXPECT_LT(x, 1.0f);
}

TEST(Adam, RejectsWrongSizes) {
  Adam adam(2, {});
  std::vector<float> p(3), g(2);
  EXPECT_THROW(adam.step(p, g), InvalidArgument);
}

TEST(RmsProp, OneStepFollowsTheFormula) {
  RmsProp opt(1, {.lr = 0.01f, .decay = 0.9f, .eps = 0.1f});
  std::vector<float> p{2.0f};
  const std::vector<float> g{1.5f};
  opt.step(p, g);
  const double ms = 0.1 * 1.5 * 1.5;
  EXPECT_NEAR(p[0], 2.0 - 0.01 * 1.5 / std::sqrt(ms + 0.1), 1e-6);
  std::vector<float> q{2.0f};
  RmsProp shared(1, {.lr = 0.01f, .decay = 0.9f, .eps = 0.1f});
  shared.step_shared(q.data(), g);
  EXPECT_EQ(p, q);
}

TEST(Clip, ScalesOnlyAboveTheLimit) {
  std::vector<float> g{3.0f, 4.0f};
  EXPECT_FLOAT_EQ(clip_global_norm(g, 10.0f), 5.0f);
  EXPECT_FLOAT_EQ(g[0], 3.0f);
  EXPECT_FLOAT_EQ(clip_global_norm(g, 1.0f), 5.0f);
  EXPECT_NEAR(global_norm(g), 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(g[1] / g[0], 4.0f / 3.0f);
}

}  // namespace
}  // namespace shoal::nn
