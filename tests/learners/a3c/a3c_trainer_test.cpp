// A3C training: config errors, checkpoint round trip and resume, a learning test on a tiny map
// (the sampled policy wins far more often after a short training than before), a multi-worker
// run (the ThreadSanitizer target: `tsan` preset, filter A3cTrainer.*), heat maps, statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/stats.h"
#include "learners/a3c/trainer.h"
#include "learners/nn/checkpoint.h"
#include "test_util.h"

namespace shoal::a3c {
namespace {

using testing::error_message;

const std::string kTiny = std::string(SHOAL_TEST_DATA_DIR) + "/kong_tiny.csv";

// A small, fast MLP + ICM on the tiny map's grid observation.
nlohmann::json tiny_config(std::int64_t workers, std::int64_t episode_steps) {
  return a3c_preset("mlp", {{"workers", workers},
                            {"envs_per_worker", 16},
                            {"rollout", 10},
                            {"hidden", 32},
                            {"mlp_hidden", 32},
                            {"icm_hidden", 32},
                            {"lr", 3e-3},
                            {"loss_scale", 1},  // not the default schedule's 20
                            {"log_interval_s", 1e6},
                            // Evaluate as trained (action repeat 4, the same cap).
                            {"eval_action_repeat", 0},
                            {"eval_max_episode_steps", 0},
                            {"env", {{"maps", {kTiny}}, {"max_episode_steps", episode_steps}}}});
}

TEST(A3cConfigTest, UnknownKeyIsNamed) {
  const auto msg = error_message<ConfigError>([] { parse_a3c_config({{"learning_rate", 1e-4}}); });
  EXPECT_NE(msg.find("'learning_rate'"), std::string::npos) << msg;
}

TEST(A3cConfigTest, BadValuesAreNamed) {
  auto msg = error_message<ConfigError>([] { parse_a3c_config({{"encoder", "rnn"}}); });
  EXPECT_NE(msg.find("encoder"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"gamma", 1.5}}); });
  EXPECT_NE(msg.find("gamma"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"workers", 0}}); });
  EXPECT_NE(msg.find("workers"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"rollout", "20"}}); });
  EXPECT_NE(msg.find("rollout"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"core", "gru"}}); });
  EXPECT_NE(msg.find("core"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"env", 3}}); });
  EXPECT_NE(msg.find("env"), std::string::npos) << msg;
  // A conv encoder on grid observations is caught when the model is built.
  msg = error_message<ConfigError>([] {
    Trainer t(parse_a3c_config({{"encoder", "conv"}, {"env", {{"obs", "grid"}}}}));
  });
  EXPECT_NE(msg.find("pixels"), std::string::npos) << msg;
  // The env's own keys are checked by the env.
  msg = error_message<ConfigError>([] { Trainer t(parse_a3c_config({{"env", {{"colour", 1}}}})); });
  EXPECT_NE(msg.find("'colour'"), std::string::npos) << msg;
}

TEST(A3cTrainer, CheckpointRoundTripAndResume) {
  const auto cfg = parse_a3c_config(tiny_config(1, 12));
  Trainer a(cfg);
  a.train(800);
  const auto path = (std::filesystem::temp_directory_path() / "shoal_a3c_ckpt_test.bin").string();
  a.save(path);
  Trainer b(cfg);
  b.load(path);
  ASSERT_EQ(a.params().size(), b.params().size());
  for (std::size_t i = 0; i < a.params().size(); ++i) ASSERT_EQ(a.params()[i], b.params()[i]) << i;
  EXPECT_EQ(b.progress().steps, a.progress().steps);
  EXPECT_EQ(b.progress().episodes, a.progress().episodes);
  // The optimizer state round-trips too: saving the loaded trainer gives the same tensors.
  const auto path2 = path + ".2";
  b.save(path2);
  const auto ca = nn::load_checkpoint(path), cb = nn::load_checkpoint(path2);
  ASSERT_EQ(ca.tensors.size(), cb.tensors.size());
  for (std::size_t k = 0; k < ca.tensors.size(); ++k) {
    EXPECT_EQ(ca.tensors[k].name, cb.tensors[k].name);
    // Bit for bit: the envs' state travels as bytes in float words, some of them NaN patterns.
    const auto& x = ca.tensors[k].data;
    const auto& y = cb.tensors[k].data;
    ASSERT_EQ(x.size(), y.size()) << ca.tensors[k].name;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << ca.tensors[k].name;
  }
  EXPECT_EQ(cb.meta["workers"][0]["adam_steps"], ca.meta["workers"][0]["adam_steps"]);
  EXPECT_GT(ca.meta["workers"][0]["adam_steps"].get<std::int64_t>(), 0);
  // Resuming continues from the saved counters.
  b.train(1600);
  EXPECT_GE(b.progress().steps, 1600);
  // A checkpoint of another network is refused, naming the file.
  auto other = tiny_config(1, 12);
  other["hidden"] = 16;
  Trainer c(parse_a3c_config(other));
  const auto msg = error_message<FileError>([&] { c.load(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  std::filesystem::remove(path);
  std::filesystem::remove(path2);
}

TEST(A3cTrainer, TinyMapIsSolvedAfterShortTraining) {
  // The princess is 9 cells right of the player (5 "right" steps); episodes end after 12 steps,
  // so an untrained, near-uniform policy rarely gets there.
  const auto cfg = parse_a3c_config(tiny_config(2, 12));
  Trainer t(cfg);
  const double before = evaluate_policy(cfg, t.params(), 300, 77).success_rate();
  t.train(60000);
  const double after = evaluate_policy(cfg, t.params(), 300, 78).success_rate();
  // 300 episodes each: a binomial standard error of at most 0.03, so a 0.5 gap is no accident.
  EXPECT_LT(before, 0.15);
  EXPECT_GT(after, before + 0.5) << "before " << before << " after " << after;
  EXPECT_GT(t.progress().episodes, 0);
}

TEST(A3cTrainer, TwoWorkersShareParametersAsynchronously) {
  // Two threads updating the shared parameters at once (run under the tsan preset: no race).
  const auto cfg = parse_a3c_config(tiny_config(2, 12));
  Trainer t(cfg);
  const std::vector<float> p0(t.params().begin(), t.params().end());
  std::vector<TrainProgress> logs;
  t.train(2000, 2.0, [&](const TrainProgress& p) { logs.push_back(p); });
  const auto p = t.progress();
  EXPECT_GE(p.steps, 2000);
  EXPECT_GE(p.updates, 2000 / (16 * 10));
  ASSERT_FALSE(logs.empty());
  EXPECT_EQ(logs.back().steps, p.steps);
  double moved = 0;
  for (std::size_t i = 0; i < p0.size(); ++i) moved += std::abs(t.params()[i] - p0[i]);
  EXPECT_GT(moved, 0);
  for (float v : t.params()) ASSERT_TRUE(std::isfinite(v));
  const auto j = to_json(logs.back());
  for (const char* key :
       {"steps", "episodes", "success_rate", "mean_return", "policy_loss", "value_loss", "entropy",
        "inverse_loss", "forward_loss", "intrinsic_reward", "steps_per_s"})
    EXPECT_TRUE(j.contains(key)) << key;
}

TEST(A3cTrainer, LstmCoreTrainsAndResumes) {
  // The recurrent core through the whole loop: two workers, checkpoint, resume.
  auto j = tiny_config(2, 12);
  j["core"] = "lstm";
  const auto cfg = parse_a3c_config(j);
  Trainer t(cfg);
  t.train(1500);
  for (float v : t.params()) ASSERT_TRUE(std::isfinite(v));
  const auto path = (std::filesystem::temp_directory_path() / "shoal_a3c_lstm.bin").string();
  t.save(path);
  Trainer u(cfg);
  u.load(path);
  u.train(3000);
  EXPECT_GE(u.progress().steps, 3000);
  EXPECT_GE(evaluate_policy(cfg, u.params(), 20, 5).episodes, 20);
  std::filesystem::remove(path);
}

TEST(A3cTrainer, HeatMapCoversEveryFreeCell) {
  const auto cfg = parse_a3c_config(tiny_config(1, 12));
  Trainer t(cfg);
  const HeatMap h = action_heat_map(cfg, t.params());
  ASSERT_EQ(h.rows * h.cols * 6, static_cast<std::int64_t>(h.probs.size()));
  EXPECT_EQ(h.action_names,
            (std::vector<std::string>{"left", "right", "jump", "up", "down", "stay"}));
  ASSERT_EQ(h.tile_rgb.size(), static_cast<std::size_t>(h.rows * h.cols * 3));
  std::int64_t free = 0;
  for (std::int64_t c = 0; c < h.rows * h.cols; ++c) {
    const bool is_free = h.probs[c * 6] >= 0;
    for (int a = 1; a < 6; ++a) EXPECT_EQ(h.probs[c * 6 + a] >= 0, is_free) << c;
    if (!is_free) continue;
    ++free;
    double sum = 0;
    for (int a = 0; a < 6; ++a) sum += h.probs[c * 6 + a];
    EXPECT_NEAR(sum, 1.0, 1e-4);
  }
  EXPECT_EQ(free, 14 * 13 - 1);  // 13 open rows of 14 cells, less the princess
  const auto path = (std::filesystem::temp_directory_path() / "shoal_a3c_heat.png").string();
  write_heat_map_png(path, h);
  EXPECT_TRUE(std::filesystem::exists(path));
  std::filesystem::remove(path);
}

TEST(A3cStats, StudentTAndWelchAgainstKnownValues) {
  EXPECT_NEAR(student_t_cdf(1.0, 1.0), 0.75, 1e-9);  // Cauchy
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.776445, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.975, 1e6), 1.959966, 1e-4);
  // scipy.stats.ttest_ind([1..5], [2,4,..,10], equal_var=False): t = -1.8974, p = 0.1075.
  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {2, 4, 6, 8, 10};
  const auto w = welch_t_test(a, b);
  EXPECT_NEAR(w.t, -1.897367, 1e-5);
  EXPECT_NEAR(w.df, 5.882353, 1e-5);
  EXPECT_NEAR(w.p_two_sided, 0.1075, 5e-4);
  const auto s = summarize(a);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_NEAR(s.std, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci_high() - s.mean, 2.776445 * std::sqrt(2.5 / 5), 1e-4);
}

}  // namespace
}  // namespace shoal::a3c
