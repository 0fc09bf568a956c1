// WorldModel::sequence_loss against the loss of docs/world_model.md computed with plain loops
// (wm_reference.h for T and G, in double): for every sequence b and real step j,
//   goal_bce    += norm * BCE(G(T^j(E(o_t)), E(goal_b)), goal label of step j)
//   consistency += norm * lambda_C * mean_i (T^j(E(o_t))_i - E(o_{t+j})_i)^2
// with padded steps left out. The encoder E is the model's own encode(); what is checked is
// which latent meets which label and which target, the masking and the normalisation. (The
// gradient checks would pass with goal labels off by one; this would not.)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "learners/world_model/model.h"
#include "wm_reference.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

constexpr std::int64_t kImages = 8;
constexpr std::int64_t kH = 3;

struct LossCase {
  WorldModel model{testing::small_shape()};
  ParamVector params = testing::random_params(model, 21);
  std::vector<std::uint8_t> pixels = std::vector<std::uint8_t>(kImages * 784);
  SequenceBatch batch;
  std::vector<std::int64_t> lengths = {3, 1, 2};

  LossCase() {
    CounterRng rng(4, 0, 0, RngStream::Bench);
    for (auto& p : pixels) p = static_cast<std::uint8_t>(rng.uniform_int(256));
    const std::int64_t n = static_cast<std::int64_t>(lengths.size());
    batch.resize(n, kH);
    // Sequence 0: three steps, goal reached on the last; 1: one step, goal reached; 2: two
    // steps, no goal. Padded slots hold arbitrary ids and actions, which must not matter.
    const std::int32_t obs[3][kH + 1] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {6, 2, 5, 1}};
    const std::int32_t acts[3][kH] = {{1, 3, 0}, {2, 1, 1}, {0, 2, 3}};
    const std::int32_t goals[3] = {7, 3, 0};
    for (std::int64_t b = 0; b < n; ++b) {
      batch.goal_image[b] = goals[b];
      for (std::int64_t j = 0; j <= kH; ++j) batch.obs[b * (kH + 1) + j] = obs[b][j];
      for (std::int64_t j = 0; j < kH; ++j) {
        batch.actions[b * kH + j] = acts[b][j];
        batch.weight[b * kH + j] = j < lengths[b] ? 1.0f : 0.0f;
      }
    }
    batch.goal[0 * kH + 2] = 1.0f;
    batch.goal[1 * kH + 0] = 1.0f;
  }

  std::vector<double> encode_one(std::int32_t id) const {
    EncoderCache cache;
    std::vector<float> z(model.shape().latent);
    const std::uint8_t* row = pixels.data() + std::int64_t{id} * 784;
    model.encode(params.data(), &row, 1, z.data(), cache);
    return {z.begin(), z.end()};
  }

  // The reference loss of sequences [begin, end) with weight `norm` per real step.
  LossParts reference(std::int64_t begin, std::int64_t end, double norm, double lambda) const {
    LossParts r;
    for (std::int64_t b = begin; b < end; ++b) {
      std::vector<double> h = encode_one(batch.obs[b * (kH + 1)]);
      const std::vector<double> goal = encode_one(batch.goal_image[b]);
      for (std::int64_t j = 1; j <= lengths[b]; ++j) {
        h = testing::reference_step(model, params.data(), h, batch.actions[b * kH + j - 1]);
        const double z = testing::reference_goal_logit(model, params.data(), h, goal);
        const double t = batch.goal[b * kH + j - 1];
        // BCE on a logit: -t log s(z) - (1 - t) log(1 - s(z)) = log(1 + e^z) - t z.
        r.goal_bce += norm * (std::log1p(std::exp(z)) - t * z);
        const std::vector<double> target = encode_one(batch.obs[b * (kH + 1) + j]);
        double mse = 0;
        for (std::size_t i = 0; i < h.size(); ++i) mse += (h[i] - target[i]) * (h[i] - target[i]);
        r.consistency += norm * lambda * mse / static_cast<double>(h.size());
      }
    }
    return r;
  }

  LossParts model_loss(std::int64_t begin, std::int64_t end, float norm, float lambda) const {
    LossWorkspace ws;
    return model.sequence_loss(params.data(), pixels.data(), batch, begin, end, norm,
                               {lambda, false}, nullptr, ws);
  }
};

void expect_close(const LossParts& got, const LossParts& want) {
  EXPECT_NEAR(got.goal_bce, want.goal_bce, 1e-5 * std::abs(want.goal_bce) + 1e-7);
  EXPECT_NEAR(got.consistency, want.consistency, 1e-4 * std::abs(want.consistency) + 1e-7);
}

TEST(SequenceLoss, EqualsThePlainLoopBceAndConsistency) {
  const LossCase c;
  const double norm = 1.0 / 6.0;  // 3 + 1 + 2 real steps: the batch mean
  const LossParts want = c.reference(0, 3, norm, 0.7);
  ASSERT_GT(want.goal_bce, 0);
  ASSERT_GT(want.consistency, 0);
  expect_close(c.model_loss(0, 3, static_cast<float>(norm), 0.7f), want);
}

// A chunk of the batch is scored with the whole batch's normalisation, and chunks add up.
TEST(SequenceLoss, ChunksUseTheBatchNormalisationAndAddUp) {
  const LossCase c;
  const double norm = 1.0 / 6.0;
  const auto first = c.model_loss(0, 1, static_cast<float>(norm), 1.0f);
  const auto rest = c.model_loss(1, 3, static_cast<float>(norm), 1.0f);
  expect_close(first, c.reference(0, 1, norm, 1.0));
  expect_close(rest, c.reference(1, 3, norm, 1.0));
  expect_close({first.goal_bce + rest.goal_bce, first.consistency + rest.consistency},
               c.reference(0, 3, norm, 1.0));
}

// Moving a goal label by one step changes the loss by the reference's amount: the labels are
// read at the step they belong to.
TEST(SequenceLoss, FollowsTheGoalLabelOfEachStep) {
  LossCase c;
  c.batch.goal[0 * kH + 2] = 0.0f;
  c.batch.goal[0 * kH + 1] = 1.0f;
  const double norm = 1.0 / 6.0;
  expect_close(c.model_loss(0, 3, static_cast<float>(norm), 0.5f), c.reference(0, 3, norm, 0.5));
}

TEST(SequenceLoss, LambdaZeroDropsTheConsistencyTerm) {
  const LossCase c;
  const auto got = c.model_loss(0, 3, 0.25f, 0.0f);
  EXPECT_EQ(got.consistency, 0.0);
  expect_close(got, c.reference(0, 3, 0.25, 0.0));
}

}  // namespace
}  // namespace shoal::wm
