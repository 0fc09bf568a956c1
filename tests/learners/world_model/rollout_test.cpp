// The rollout kernel: fixed-order products, batched == single-sample rollouts bit for bit, the
// BFS expansion == plain steps, any thread count, and agreement with nn::GruCell::forward.
#include "learners/world_model/rollout.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "learners/world_model/fixed_gemm.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

TEST(FixedGemm, ColumnsDoNotDependOnTheBatch) {
  // Odd sizes exercise every tile width and the scalar row remainder.
  for (const auto& [m, k, n] : {std::tuple{256, 128, 37}, {45, 17, 13}, {7, 3, 5}}) {
    const Eigen::MatrixXf w = Eigen::MatrixXf::Random(m, k), x = Eigen::MatrixXf::Random(k, n);
    Eigen::MatrixXf out(m, n), one(m, 1);
    fixed_gemm(w.data(), m, k, m, x.data(), k, n, out.data(), m);
    for (int j = 0; j < n; ++j) {
      fixed_gemm(w.data(), m, k, m, x.data() + j * k, k, 1, one.data(), m);
      ASSERT_EQ(0, std::memcmp(one.data(), out.col(j).data(), sizeof(float) * m)) << m << " " << j;
    }
    const Eigen::MatrixXf ref = w * x;
    EXPECT_LT((ref - out).cwiseAbs().maxCoeff(), 1e-4f);
  }
}

struct RolloutFixture : ::testing::Test {
  WorldModel model{ModelShape{4, 128, 8, 32}};
  ParamVector params = testing::random_params(model, 3);
  GruKernel kernel = make_gru_kernel(model.gru(), params.data());
  static constexpr int64_t kB = 37, kK = 6;
  std::vector<float> z = std::vector<float>(128 * kB);
  std::vector<int32_t> actions = std::vector<int32_t>(kB * kK);
  void SetUp() override {
    CounterRng rng(5, 0, 0, RngStream::Bench);
    for (auto& v : z) v = 2 * rng.uniform_float() - 1;
    for (auto& a : actions) a = static_cast<int32_t>(rng.uniform_int(4));
  }
};

TEST_F(RolloutFixture, BatchedEqualsSingleSampleStepByStepBitwise) {
  std::vector<float> batched(128 * kB * (kK + 1));
  rollout(kernel, z.data(), kB, actions, kK, batched.data(), {2, 5});
  RolloutScratch s;
  for (int64_t b = 0; b < kB; ++b) {
    std::vector<float> h(z.begin() + b * 128, z.begin() + (b + 1) * 128), next(128);
    for (int64_t j = 0; j < kK; ++j) {
      gru_step(kernel, h.data(), &actions[b * kK + j], 1, next.data(), s);
      h.swap(next);
      ASSERT_EQ(0, std::memcmp(h.data(), batched.data() + ((j + 1) * kB + b) * 128, 128 * 4))
          << "sequence " << b << " step " << j + 1;
    }
  }
}

TEST_F(RolloutFixture, ThreadsAndChunksDoNotChangeTheBits) {
  std::vector<float> a(128 * kB * (kK + 1)), b(a.size());
  rollout(kernel, z.data(), kB, actions, kK, a.data(), {1, 0});
  rollout(kernel, z.data(), kB, actions, kK, b.data(), {2, 3});
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * 4));
}

TEST_F(RolloutFixture, ExpandEqualsOneStepPerAction) {
  std::vector<float> children(128 * kB * 4), step(128);
  RolloutScratch s;
  gru_expand(kernel, z.data(), kB, children.data(), s);
  for (int64_t p = 0; p < kB; ++p)
    for (int32_t a = 0; a < 4; ++a) {
      gru_step(kernel, z.data() + p * 128, &a, 1, step.data(), s);
      ASSERT_EQ(0, std::memcmp(step.data(), children.data() + (p * 4 + a) * 128, 128 * 4));
    }
}

// Against the nn core's GRU (Eigen products, libm exp): the same function up to float rounding.
// The kernel sums in a different order and uses exp_poly (~1e-7 relative), so agreement is to a
// few 1e-6 after one step.
TEST_F(RolloutFixture, MatchesGruCellForward) {
  nn::Matrix x = nn::Matrix::Zero(4, kB), h = Eigen::Map<nn::Matrix>(z.data(), 128, kB);
  for (int64_t b = 0; b < kB; ++b) x(actions[b * kK], b) = 1.0f;
  nn::GruStep ref;
  model.gru().forward(params.data(), x, h, ref);
  std::vector<float> out(128 * kB);
  std::vector<int32_t> a0(kB);
  for (int64_t b = 0; b < kB; ++b) a0[b] = actions[b * kK];
  RolloutScratch s;
  gru_step(kernel, z.data(), a0.data(), kB, out.data(), s);
  const float err = (ref.h - Eigen::Map<nn::Matrix>(out.data(), 128, kB)).cwiseAbs().maxCoeff();
  EXPECT_LT(err, 5e-6f);
}

TEST_F(RolloutFixture, BadActionsAreRejected) {
  std::vector<float> out(128 * kB * (kK + 1));
  auto bad = actions;
  bad[11] = 4;
  EXPECT_THROW(rollout(kernel, z.data(), kB, bad, kK, out.data(), {}), InvalidArgument);
  EXPECT_THROW(rollout(kernel, z.data(), kB, std::span(actions).first(5), kK, out.data(), {}),
               InvalidArgument);
}

}  // namespace
}  // namespace shoal::wm
