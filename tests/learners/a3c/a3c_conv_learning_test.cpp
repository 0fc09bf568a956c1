// The conv encoder learns: on a one-floor map with random starts left and right of the princess
// (tests/data/kong_floor.csv), the direction to go is only in the pixels, so a policy that
// ignores its input stays near the untrained success rate. One worker (one core).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "learners/a3c/evaluate.h"
#include "learners/a3c/trainer.h"

namespace shoal::a3c {
namespace {

const std::string kFloor = std::string(SHOAL_TEST_DATA_DIR) + "/kong_floor.csv";

TEST(A3cConvLearning, PixelPolicyLearnsTheOneFloorMap) {
  // 42 x 42 x 4 pixels through the conv network and the ICM; episodes of 5 steps (up to 20
  // frames). Evaluation: the training protocol (action repeat 4), actions sampled.
  constexpr std::int64_t kMaxSteps = 40000;
  const auto cfg = parse_a3c_config(
      a3c_preset("conv", {{"workers", 1},
                          {"envs_per_worker", 16},
                          {"rollout", 5},
                          {"lr", 1e-3},
                          {"hidden", 64},
                          {"icm_hidden", 64},
                          {"eval_action_repeat", 0},
                          {"eval_max_episode_steps", 0},
                          {"log_interval_s", 1e6},
                          {"env", {{"maps", {kFloor}}, {"rpp", true}, {"max_episode_steps", 5}}}}));
  Trainer t(cfg);
  const std::vector<float> p0(t.params().begin(), t.params().end());
  const double before = evaluate_policy(cfg, t.params(), 300, 7).success_rate();
  const auto start = std::chrono::steady_clock::now();
  t.set_success_threshold(0.9);
  t.train(kMaxSteps, 0.9);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double after = evaluate_policy(cfg, t.params(), 300, 8).success_rate();
  // 300 episodes: a binomial standard error of at most 0.03.
  EXPECT_LT(before, 0.5);
  EXPECT_GE(after, 0.8) << "before " << before << ", after " << t.progress().steps << " steps";
  EXPECT_GE(t.progress().converged_at, 0) << "the running success never reached 0.9";
  // The conv layers learned too: a broken conv backward pass leaves them where they started
  // (the heads alone could still use the random features). Adam moves a weight by up to lr per
  // update: here 9-17% of their initial size in about 450 updates.
  for (int k = 1; k <= 4; ++k) {
    const auto& w = t.model().layout().find("policy.enc.conv" + std::to_string(k) + ".w");
    double moved = 0, size = 0;
    for (std::int64_t i = w.offset; i < w.offset + w.size(); ++i) {
      moved += std::abs(t.params()[i] - p0[i]);
      size += std::abs(p0[i]);
    }
    EXPECT_GT(moved / size, 0.02) << "conv" << k;
  }
  RecordProperty("steps", static_cast<int>(t.progress().steps));
  RecordProperty("seconds", static_cast<int>(seconds));
  std::printf("conv learning: success %.3f -> %.3f in %lld steps, %.1f s\n", before, after,
              static_cast<long long>(t.progress().steps), seconds);
}

}  // namespace
}  // namespace shoal::a3c
