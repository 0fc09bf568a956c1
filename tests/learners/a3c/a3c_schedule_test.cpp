// The A3C schedules: preset expansion and its errors, the loss scale and the separate clipping
// of the policy and ICM gradients (by hand), rollouts cut at episode ends, the reference
// schedule's 16 workers, one-worker determinism, the evaluation protocol and the symbolic
// observation's features.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "learners/a3c/a3c_loss.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/trainer.h"
#include "test_util.h"

namespace shoal::a3c {
namespace {

using testing::error_message;

const std::string kTiny = std::string(SHOAL_TEST_DATA_DIR) + "/kong_tiny.csv";

// A small MLP + ICM on the tiny map's symbolic observation.
nlohmann::json tiny(const std::string& presets, nlohmann::json extra = nlohmann::json::object()) {
  nlohmann::json j = {{"hidden", 32},
                      {"mlp_hidden", 32},
                      {"icm_hidden", 32},
                      {"log_interval_s", 1e6},
                      {"env", {{"maps", {kTiny}}, {"max_episode_steps", 12}}}};
  j.merge_patch(extra);
  return a3c_preset(presets, j);
}

TEST(A3cPresets, ReferenceScheduleOnTheSymbolicNetwork) {
  const A3cConfig c = parse_a3c_config(a3c_preset("symbolic,reference", {}));
  EXPECT_EQ(c.workers, 16);
  EXPECT_EQ(c.envs_per_worker, 1);
  EXPECT_EQ(c.rollout, 20);
  EXPECT_DOUBLE_EQ(c.lr, 1e-4);
  EXPECT_DOUBLE_EQ(c.grad_clip, 40);
  EXPECT_EQ(c.clip, Clip::Separate);
  EXPECT_DOUBLE_EQ(c.loss_scale, 20);
  EXPECT_TRUE(c.cut_at_episode_end);
  EXPECT_EQ(c.encoder, Encoder::Mlp);
  EXPECT_EQ(c.env["obs"], "symbolic");
  EXPECT_EQ(c.env["max_episode_steps"], 500);
  EXPECT_EQ(c.env["action_repeat"], 4);
  // The order of the names does not matter, a config's "preset" key is the same as the
  // command line's, and the config's own keys win over both.
  EXPECT_EQ(to_json(parse_a3c_config(a3c_preset("reference,symbolic", {}))), to_json(c));
  EXPECT_EQ(to_json(parse_a3c_config({{"preset", "symbolic,reference"}})), to_json(c));
  EXPECT_EQ(to_json(parse_a3c_config({{"preset", {"symbolic", "reference"}}})), to_json(c));
  const A3cConfig d =
      parse_a3c_config(a3c_preset("symbolic", {{"preset", "reference"}, {"lr", 3e-4}}));
  EXPECT_DOUBLE_EQ(d.lr, 3e-4);
  EXPECT_EQ(d.workers, 16);
  // The reference schedule alone is the conv network on pixels (the curriculum paper's setup).
  const A3cConfig r = parse_a3c_config(a3c_preset("reference", {}));
  EXPECT_EQ(r.encoder, Encoder::Conv);
  EXPECT_EQ(r.envs_per_worker, 1);
  // A small network without a schedule gets "fast", the schedule the comparison of docs/a3c.md
  // chose; the conv network keeps its own batch.
  for (const char* net : {"symbolic", "mlp"}) {
    const A3cConfig alone = parse_a3c_config(a3c_preset(net, {}));
    EXPECT_EQ(to_json(alone),
              to_json(parse_a3c_config(a3c_preset(std::string(net) + ",fast", {}))));
    EXPECT_EQ(alone.envs_per_worker, 8);
    EXPECT_DOUBLE_EQ(alone.lr, 4e-4);
  }
  // "sync" is "fast" on one worker, the rest equal.
  nlohmann::json sync = to_json(parse_a3c_config(a3c_preset("symbolic,sync", {})));
  const nlohmann::json fast = to_json(parse_a3c_config(a3c_preset("symbolic,fast", {})));
  EXPECT_EQ(sync.at("workers"), 1);
  sync["workers"] = fast.at("workers");
  EXPECT_EQ(sync, fast);
  const A3cConfig conv = parse_a3c_config(a3c_preset("conv", {}));
  EXPECT_EQ(conv.envs_per_worker, 32);
  EXPECT_DOUBLE_EQ(conv.loss_scale, 1);
  // "camera" is "conv" (its schedule too) through the player camera, at its 42 x 42.
  nlohmann::json camera = to_json(parse_a3c_config(a3c_preset("camera", {})));
  EXPECT_EQ(camera.at("env").at("camera"), "player");
  EXPECT_EQ(camera.at("env").at("obs_size"), 42);
  camera["env"].erase("camera");
  camera["env"].erase("obs_size");
  EXPECT_EQ(camera, to_json(conv));
  EXPECT_EQ(make_model(parse_a3c_config(a3c_preset("camera,sync", {})))->input_size(), 4 * 42 * 42);
}

TEST(A3cPresets, BadNamesAndKeysAreNamed) {
  auto msg = error_message<ConfigError>([] { a3c_preset("mlp,referense", {}); });
  EXPECT_NE(msg.find("'referense'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"reference\""), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"preset", "quick"}}); });
  EXPECT_NE(msg.find("'quick'"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"preset", 3}}); });
  EXPECT_NE(msg.find("'preset' = 3"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config(a3c_preset("reference", {{"lr_", 1}})); });
  EXPECT_NE(msg.find("'lr_'"), std::string::npos) << msg;
  msg = error_message<ConfigError>([] { parse_a3c_config({{"clip", "both"}}); });
  EXPECT_NE(msg.find("'clip' = \"both\""), std::string::npos) << msg;
  // A rollout cut at an episode end is one env's.
  msg = error_message<ConfigError>([] {
    parse_a3c_config(a3c_preset("reference", {{"envs_per_worker", 4}}));
  });
  EXPECT_NE(msg.find("'envs_per_worker' = 1; it is 4"), std::string::npos) << msg;
  // A map the env rejects is named when the trainer is built.
  msg = error_message<FileError>([] {
    Trainer t(parse_a3c_config(tiny("symbolic", {{"env", {{"maps", {"no_such_map.csv"}}}}})));
  });
  EXPECT_NE(msg.find("no_such_map.csv"), std::string::npos) << msg;
}

TEST(A3cClip, ScaleThenSeparateOrJointNorms) {
  // Policy part (3, 4): norm 5; ICM part (0, 12, 5): norm 13. Scale 20: norms 100 and 260.
  const std::vector<float> g0 = {3, 4, 0, 12, 5};
  std::vector<float> g = g0;
  GradNorms n = scale_and_clip(g, 2, 20.0f, 40.0f, Clip::Separate);
  EXPECT_FLOAT_EQ(n.policy, 100);
  EXPECT_FLOAT_EQ(n.icm, 260);
  // Each part clipped to 40 on its own: (60, 80) * 0.4 and (0, 240, 100) * 40 / 260.
  const std::vector<float> separate = {24, 32, 0, 240.0f * 40 / 260, 100.0f * 40 / 260};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(g[i], separate[i], 1e-4) << i;
  g = g0;
  n = scale_and_clip(g, 2, 20.0f, 40.0f, Clip::Joint);
  // Joint: norm sqrt(100^2 + 260^2); every element scaled by 40 / that.
  const double joint = std::sqrt(100.0 * 100 + 260.0 * 260);
  EXPECT_NEAR(n.policy, joint, 1e-3);
  EXPECT_EQ(n.icm, 0);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(g[i], g0[i] * 20 * 40 / joint, 1e-4) << i;
  // Below the limit nothing is clipped.
  g = g0;
  scale_and_clip(g, 2, 1.0f, 40.0f, Clip::Separate);
  EXPECT_EQ(g, g0);
}

TEST(A3cSchedule, RolloutsAreCutAtEpisodeEnds) {
  // Episodes last at most 12 steps: cut rollouts hold at most 12 steps each, uncut ones 20.
  const auto cut = parse_a3c_config(
      tiny("symbolic", {{"workers", 1}, {"envs_per_worker", 1}, {"cut_at_episode_end", true}}));
  Trainer a(cut);
  a.train(600);
  EXPECT_GE(a.progress().updates, 600 / 12);
  EXPECT_GT(a.progress().episodes, 600 / 12 - 1);
  auto whole = cut;
  whole.cut_at_episode_end = false;
  Trainer b(whole);
  b.train(600);
  EXPECT_EQ(b.progress().updates, 30);
  EXPECT_EQ(b.progress().steps, 600);
}

TEST(A3cSchedule, ReferenceScheduleRunsSixteenWorkers) {
  // Both cores the reference allows: the frame-stack feed-forward one and the LSTM.
  for (const char* core : {"ff", "lstm"}) {
    const auto cfg = parse_a3c_config(tiny("symbolic,reference", {{"core", core}}));
    Trainer t(cfg);
    const std::vector<float> p0(t.params().begin(), t.params().end());
    t.train(3000);
    const auto p = t.progress();
    EXPECT_GE(p.steps, 3000) << core;
    // Every update is one env's rollout of at most 12 steps (the episode cap).
    EXPECT_GE(p.updates, 3000 / 12) << core;
    double moved = 0;
    for (std::size_t i = 0; i < p0.size(); ++i) {
      ASSERT_TRUE(std::isfinite(t.params()[i])) << core;
      moved += std::abs(t.params()[i] - p0[i]);
    }
    EXPECT_GT(moved, 0) << core;
  }
}

TEST(A3cSchedule, OneWorkerRunIsAFunctionOfItsSeed) {
  // With one worker nothing depends on timing: the same seed gives the same bits.
  auto j = tiny("symbolic", {{"workers", 1}, {"envs_per_worker", 4}, {"seed", 9}});
  const auto run = [](const nlohmann::json& c) {
    Trainer t(parse_a3c_config(c));
    t.train(2000);
    return std::make_pair(std::vector<float>(t.params().begin(), t.params().end()),
                          t.progress().episodes);
  };
  const auto a = run(j), b = run(j);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  j["seed"] = 10;
  const auto c = run(j);
  EXPECT_NE(a.first, c.first);
}

TEST(A3cEvaluation, ActionRepeatOneAndTheEpisodeCap) {
  auto cfg = parse_a3c_config(tiny("symbolic", {{"eval_max_episode_steps", 7}}));
  // The default protocol: action repeat 1, the cap from the config.
  const auto env = eval_env_config(cfg);
  EXPECT_EQ(env["action_repeat"], 1);
  EXPECT_EQ(env["max_episode_steps"], 7);
  Trainer t(cfg);
  // The princess is 9 cells (135 px) right of the player: touching needs 135 - 16 = 119 px of
  // moves, 17 frames at 7 px. Seven frames cannot get there and the map has nothing that
  // kills, so every episode runs into the cap.
  const auto r = evaluate_policy(cfg, t.params(), 50, 3);
  EXPECT_EQ(r.successes, 0);
  EXPECT_DOUBLE_EQ(r.mean_length, 7.0);
  // 0 keeps the training env's values.
  cfg.eval_action_repeat = 0;
  cfg.eval_max_episode_steps = 0;
  EXPECT_EQ(eval_env_config(cfg), cfg.env);
}

TEST(A3cSymbolic, FeaturesByHand) {
  // 2 x 2 map: wall, ladder / empty, princess; player in cell (1, 0), x offset 17 half pixels,
  // y offset 6, speed byte 176 (speed 3), jumping.
  const std::vector<std::uint8_t> row = {1, 2, 0, 20, 1, 0, 17, 6, 176, 1, 0};
  std::vector<float> f(static_cast<std::size_t>(symbolic_feature_size(2, 2)), -1.0f);
  ASSERT_EQ(f.size(), 6u * 4 + 5);
  symbolic_features(row.data(), 2, 2, f.data());
  const std::vector<float> expected = {1,          0,         0,           0,  // wall
                                       0,          1,         0,           0,  // ladder
                                       0,          0,         0,           0,  // fire
                                       0,          0,         0,           0,  // monster
                                       0,          0,         0,           1,  // princess
                                       0,          0,         1,           0,  // player
                                       17.0f / 30, 6.0f / 30, 48.0f / 128, 1, 0};
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_FLOAT_EQ(f[i], expected[i]) << i;
  // The model sizes its input from the symbolic observation.
  const auto cfg = parse_a3c_config(tiny("symbolic"));
  EXPECT_EQ(make_model(cfg)->input_size(), 6 * 16 * 16 + 5);
}

}  // namespace
}  // namespace shoal::a3c
