// BatchEnv::save_state / load_state: a loaded batch continues exactly as the saved one did, on
// any thread count, for every env and autoreset mode; a blob that does not fit is a clear error
// that leaves the batch as it was.
#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"
#include "envs/mnist_game/mnist_env_util.h"
#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

struct Case {
  std::string name;
  std::string id;
  nlohmann::json config;
};

// Every env kind, with configs whose episodes end within the run (so autoresets happen) and
// whose state lives partly outside the plain columns (pixel stacks, per-env generated levels).
std::vector<Case> cases() {
  const std::string mnist = write_fixture_dir();
  return {
      {"cartpole", "CartPole-v1", {{"max_episode_steps", 40}}},
      {"fish", "FishMaze-v0", {{"max_episode_steps", 30}}},
      {"mnist_pixels",
       "MnistGame-v0",
       {{"data_dir", mnist}, {"obs", "pixels"}, {"max_episode_steps", 9}}},
      {"mnist_digit",
       "MnistGame-v0",
       {{"data_dir", mnist}, {"obs", "digit"}, {"max_episode_steps", 7}}},
      {"kong_symbolic", "MonsterKong-v0", {{"obs", "symbolic"}, {"max_episode_steps", 120}}},
      {"kong_pixels_fm",
       "MonsterKong-v0",
       {{"obs", "pixels"}, {"fm", true}, {"rpp", true}, {"max_episode_steps", 120}}},
      {"kong_unlimited_levels",
       "MonsterKong-v0",
       {{"obs", "pixels"},
        {"fm", true},
        {"max_episode_steps", 60},
        {"levels", {{"family", "target"}, {"start", 0}, {"count", 0}}}}},
  };
}

std::unique_ptr<BatchEnv> make(const Case& c, int64_t n, AutoresetMode mode, int threads) {
  MakeOptions options;
  options.num_envs = n;
  options.autoreset = mode;
  options.config = c.config;
  options.parallel = {threads, 7, false};
  return make_env(c.id, options);
}

// Every output of k steps (actions a pure function of env, step and a salt), as bytes. Under
// Disabled the envs that ended are reset (masked) before the next step.
std::vector<uint8_t> run(BatchEnv& env, int k, uint32_t salt) {
  std::vector<uint8_t> out;
  auto add = [&](auto span) {
    const auto* p = reinterpret_cast<const uint8_t*>(span.data());
    out.insert(out.end(), p, p + span.size_bytes());
  };
  const int64_t n = env.num_envs();
  std::vector<int32_t> actions(n);
  std::vector<uint8_t> ended(n);
  for (int t = 0; t < k; ++t) {
    if (env.autoreset_mode() == AutoresetMode::Disabled) {
      for (int64_t i = 0; i < n; ++i) ended[i] = env.terminated()[i] | env.truncated()[i];
      env.reset_masked(ended);
    }
    for (int64_t i = 0; i < n; ++i) actions[i] = random_action(i, salt + t, env.spec().num_actions);
    env.step(actions);
    add(env.observation_bytes());
    add(env.reward());
    add(env.terminated());
    add(env.truncated());
    add(env.episode_return());
    add(env.episode_length());
    for (const auto& key : env.spec().info_keys) add(env.info(key));
    for (const auto& o : env.spec().outputs) add(env.output_bytes(o.name));
    add(env.final_observation_bytes());
    add(env.final_mask());
  }
  return out;
}

TEST(BatchState, LoadThenStepRepeatsTheSavedBatchsSteps) {
  for (const auto& c : cases()) {
    for (auto mode : {AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled}) {
      SCOPED_TRACE(c.name + " " + autoreset_name(mode));
      const int t = 50, k = 80;
      auto env = make(c, 37, mode, 1);
      env->reset(uint64_t{11});
      run(*env, t, 0);
      const auto blob = env->save_state();
      const auto first = run(*env, k, 1000);
      env->load_state(blob);
      EXPECT_TRUE(run(*env, k, 1000) == first) << "the same batch after load";
      // A fresh batch on two threads, loaded from the one-thread batch, steps the same.
      auto other = make(c, 37, mode, 2);
      other->load_state(blob);
      EXPECT_TRUE(run(*other, k, 1000) == first) << "another batch, two threads";
      EXPECT_TRUE(other->save_state() == env->save_state());
    }
  }
}

TEST(BatchState, ABlobThatDoesNotFitIsAClearErrorAndChangesNothing) {
  const Case fish{"fish", "FishMaze-v0", {{"max_episode_steps", 30}}};
  auto env = make(fish, 16, AutoresetMode::NextStep, 1);
  env->reset(uint64_t{3});
  run(*env, 5, 0);
  const auto before = env->save_state();
  const auto expect_error = [&](const std::vector<std::byte>& blob, const std::string& says) {
    const auto msg = error_message<InvalidArgument>([&] { env->load_state(blob); });
    EXPECT_NE(msg.find(says), std::string::npos) << msg;
    EXPECT_TRUE(env->save_state() == before) << "a failed load changed the batch: " << msg;
  };

  auto kong = make({"kong", "MonsterKong-v0", {{"obs", "grid"}}}, 16, AutoresetMode::NextStep, 1);
  kong->reset(uint64_t{3});
  expect_error(kong->save_state(), "batch state of env 'MonsterKong-v0', expected 'FishMaze-v0'");
  auto bigger = make(fish, 17, AutoresetMode::NextStep, 1);
  bigger->reset(uint64_t{3});
  expect_error(bigger->save_state(), "batch state of 17 envs, expected num_envs = 16");
  auto same_step = make(fish, 16, AutoresetMode::SameStep, 1);
  same_step->reset(uint64_t{3});
  expect_error(same_step->save_state(), "autoreset mode SameStep, expected NextStep");
  auto longer =
      make({"fish", "FishMaze-v0", {{"max_episode_steps", 31}}}, 16, AutoresetMode::NextStep, 1);
  longer->reset(uint64_t{3});
  expect_error(longer->save_state(), "\"max_episode_steps\":31");

  auto version = before;
  version[8] = std::byte{7};
  expect_error(version, "format version 7, expected 1");
  auto magic = before;
  magic[0] = std::byte{'X'};
  expect_error(magic, "not a shoal batch state");
  expect_error(std::vector<std::byte>(before.begin(), before.end() - 3), "batch state ends inside");
  auto longer_blob = before;
  longer_blob.push_back(std::byte{0});
  expect_error(longer_blob, "bytes after them");
  expect_error({}, "batch state ends inside the header");
}

}  // namespace
}  // namespace shoal
