// A resumed A3C run continues the interrupted one: with one worker, training to N, saving,
// loading into a fresh trainer and training on to 2N gives the bits of an uninterrupted run to
// 2N, because the checkpoint keeps every worker's batch of envs as data (BatchEnv::save_state),
// the LSTM states and the running-success window. train_run's resume checkpoint does the same
// through a whole run.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "learners/a3c/experiment.h"
#include "learners/a3c/trainer.h"
#include "learners/nn/checkpoint.h"

namespace shoal::a3c {
namespace {

const std::string kTiny = std::string(SHOAL_TEST_DATA_DIR) + "/kong_tiny.csv";

nlohmann::json one_worker(const std::string& preset, const std::string& core) {
  // Episodes of up to 30 steps cross the rollouts of 10 and the checkpoint at 1,000 steps.
  return a3c_preset(preset,
                    {{"workers", 1},
                     {"envs_per_worker", 4},
                     {"rollout", 10},
                     {"hidden", 32},
                     {"mlp_hidden", 32},
                     {"icm_hidden", 32},
                     {"lr", 3e-3},
                     {"core", core},
                     {"success_window", 20},
                     {"log_interval_s", 1e6},
                     {"seed", 5},
                     {"env", {{"maps", {kTiny}}, {"max_episode_steps", 30}, {"rpp", true}}}});
}

struct State {
  std::vector<float> params;
  TrainProgress progress;
};
State state_of(const Trainer& t) {
  return {std::vector<float>(t.params().begin(), t.params().end()), t.progress()};
}

void expect_same(const State& a, const State& b) {
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.progress.steps, b.progress.steps);
  EXPECT_EQ(a.progress.episodes, b.progress.episodes);
  EXPECT_EQ(a.progress.successes, b.progress.successes);
  EXPECT_EQ(a.progress.window_fill, b.progress.window_fill);
  EXPECT_EQ(a.progress.running_success, b.progress.running_success);
  EXPECT_EQ(a.progress.converged_at, b.progress.converged_at);
}

void check_resume(const std::string& preset, const std::string& core) {
  const auto cfg = parse_a3c_config(one_worker(preset, core));
  Trainer straight(cfg);
  straight.train(2000);
  const State want = state_of(straight);

  const auto path =
      (std::filesystem::temp_directory_path() / ("shoal_a3c_resume_" + preset + core + ".ckpt"))
          .string();
  Trainer first(cfg);
  first.train(1000);
  const State mid = state_of(first);
  ASSERT_GT(mid.progress.window_fill, 0);
  first.save(path, {{"note", "kept"}});
  Trainer second(cfg);
  const auto extra = second.load(path);
  EXPECT_EQ(extra.value("note", ""), "kept");
  // The window comes back as it was, not empty.
  EXPECT_EQ(second.progress().window_fill, mid.progress.window_fill);
  EXPECT_EQ(second.progress().running_success, mid.progress.running_success);
  second.train(2000);
  expect_same(state_of(second), want);
  std::filesystem::remove(path);
}

TEST(A3cResume, OneWorkerResumeIsBitExactMlp) { check_resume("mlp", "ff"); }
TEST(A3cResume, OneWorkerResumeIsBitExactSymbolicLstm) { check_resume("symbolic", "lstm"); }

TEST(A3cResume, OldCheckpointWithoutEnvStateStillLoads) {
  // A checkpoint written before the env state was saved: the envs restart with fresh seeds.
  const auto cfg = parse_a3c_config(one_worker("mlp", "ff"));
  Trainer a(cfg);
  a.train(500);
  const auto path = (std::filesystem::temp_directory_path() / "shoal_a3c_old.ckpt").string();
  a.save(path);
  nn::Checkpoint ck = nn::load_checkpoint(path);
  std::erase_if(ck.tensors,
                [](const nn::CheckpointTensor& x) { return x.name.ends_with(".envs"); });
  ck.meta.erase("byte_sizes");
  ck.meta.erase("window");
  nn::save_checkpoint(path, ck);
  Trainer b(cfg);
  b.load(path);
  EXPECT_EQ(b.progress().steps, a.progress().steps);
  EXPECT_EQ(b.progress().window_fill, 0);
  b.train(1000);
  EXPECT_GE(b.progress().steps, 1000);
  std::filesystem::remove(path);
}

TEST(A3cResume, EnvsOfAnotherConfigAreAFileErrorThatChangesNothing) {
  const auto cfg = parse_a3c_config(one_worker("mlp", "ff"));
  Trainer a(cfg);
  a.train(300);
  const auto path = (std::filesystem::temp_directory_path() / "shoal_a3c_envs.ckpt").string();
  a.save(path);
  auto other = one_worker("mlp", "ff");
  other["env"]["max_episode_steps"] = 31;
  Trainer b(parse_a3c_config(other));
  const State before = state_of(b);
  try {
    b.load(path);
    ADD_FAILURE() << "loaded envs of another config";
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("worker 0's envs do not fit this run"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\"max_episode_steps\":31"), std::string::npos) << msg;
  }
  expect_same(state_of(b), before);
  std::filesystem::remove(path);
}

TEST(A3cResume, TrainRunResumesFromItsCheckpoint) {
  // A run "killed" after its checkpoint (the checkpoint file copied aside mid-way and put back)
  // ends with the uninterrupted run's curve, convergence step and parameters.
  const auto dir = std::filesystem::temp_directory_path() / "shoal_a3c_train_run";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RunSpec spec;
  spec.config = one_worker("mlp", "ff");
  spec.max_steps = 3000;
  spec.curve_points = 10;
  spec.stop_at_threshold = false;
  spec.checkpoint_every = 900;
  spec.resume_path = (dir / "resume.ckpt").string();
  const RunResult straight = train_run(spec);
  EXPECT_FALSE(std::filesystem::exists(spec.resume_path)) << "a finished run removes it";
  ASSERT_EQ(straight.curve_steps.size(), 11u);
  EXPECT_EQ(straight.curve_steps.front(), 0);

  // The same run's first three chunks and the checkpoint it writes after them (at 920 steps:
  // chunks of 300 end at the first update past each multiple, 40 steps per update).
  {
    Trainer t(parse_a3c_config(spec.config));
    t.set_success_threshold(spec.threshold);
    for (std::int64_t s = 300; s <= 900; s += 300) t.train(s, 2.0);
    // The curve that train_run holds at this point.
    nlohmann::json extra;
    extra["curve_steps"] =
        std::vector<std::int64_t>(straight.curve_steps.begin(), straight.curve_steps.begin() + 4);
    extra["curve_success"] =
        std::vector<double>(straight.curve_success.begin(), straight.curve_success.begin() + 4);
    t.save(spec.resume_path, extra);
  }
  const RunResult resumed = train_run(spec);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.curve_steps, straight.curve_steps);
  EXPECT_EQ(resumed.curve_success, straight.curve_success);
  EXPECT_EQ(resumed.params, straight.params);
  EXPECT_EQ(resumed.episodes, straight.episodes);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shoal::a3c
