// Bad input at the API boundary: a clear message naming the value and the valid range, and
// nothing stepped or reset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "envs/fish_maze/fish_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
using ::testing::AllOf;
using ::testing::HasSubstr;

struct Snapshot {
  std::vector<FishOutput> outputs;
  bool operator==(const Snapshot& o) const {
    if (outputs.size() != o.outputs.size()) return false;
    for (std::size_t i = 0; i < outputs.size(); ++i)
      if (!same(outputs[i], o.outputs[i])) return false;
    return true;
  }
};
Snapshot snapshot(const BatchEnv& env) {
  Snapshot s;
  for (int64_t i = 0; i < env.num_envs(); ++i) s.outputs.push_back(batch_output(env, i));
  return s;
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    env_ = make_fish(4, AutoresetMode::NextStep);
    env_->reset(uint64_t{3});
    env_->step(std::vector<int32_t>{1, 2, 3, 0});
    before_ = snapshot(*env_);
  }
  void expect_unchanged() {
    EXPECT_TRUE(snapshot(*env_) == before_);
    // And the env keeps working: the next valid step equals a fresh run's.
    auto fresh = make_fish(4, AutoresetMode::NextStep);
    fresh->reset(uint64_t{3});
    fresh->step(std::vector<int32_t>{1, 2, 3, 0});
    fresh->step(std::vector<int32_t>{2, 2, 2, 2});
    env_->step(std::vector<int32_t>{2, 2, 2, 2});
    EXPECT_TRUE(snapshot(*env_) == snapshot(*fresh));
  }
  std::unique_ptr<BatchEnv> env_;
  Snapshot before_;
};

TEST_F(BadInput, ActionOutOfRange) {
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env_->step(std::vector<int32_t>{0, 1, 4, 0});
              }),
              HasSubstr("action 4 of env 2 is out of range [0, 3]"));
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env_->step(std::vector<int32_t>{-1, 1, 2, 0});
              }),
              HasSubstr("action -1 of env 0 is out of range [0, 3]"));
  expect_unchanged();
}

TEST_F(BadInput, WrongBatchLength) {
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env_->step(std::vector<int32_t>{0, 1});
              }),
              HasSubstr("actions has length 2, expected num_envs = 4"));
  EXPECT_THAT(error_message<InvalidArgument>([&] { env_->reset(std::vector<uint64_t>(5)); }),
              HasSubstr("seeds has length 5, expected num_envs = 4"));
  expect_unchanged();
}

TEST_F(BadInput, WrongMaskLength) {
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env_->reset_masked(std::vector<uint8_t>{1, 0, 1});
              }),
              HasSubstr("reset mask has length 3, expected num_envs = 4"));
  expect_unchanged();
}

TEST(BadCalls, StepBeforeReset) {
  auto env = make_fish(2, AutoresetMode::NextStep);
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env->step(std::vector<int32_t>{0, 0});
              }),
              HasSubstr("step before the first reset"));
}

TEST(BadCalls, ThreadsAndBatchSize) {
  EXPECT_THAT(error_message<InvalidArgument>([] { make_fish(0, AutoresetMode::NextStep); }),
              HasSubstr("num_envs = 0, expected at least 1"));
  auto env = make_fish(2, AutoresetMode::NextStep);
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env->set_parallel({0, 0});
              }),
              HasSubstr("threads = 0, expected >= 1"));
}

TEST(BadConfig, UnknownIdKeyTypeAndRange) {
  EXPECT_THAT(
      error_message<InvalidArgument>([] { make_env("NoSuchEnv-v0"); }),
      AllOf(HasSubstr("unknown env id 'NoSuchEnv-v0'; registered: "), HasSubstr("FishMaze-v0")));
  EXPECT_THAT(error_message<ConfigError>([] {
                make_fish(1, AutoresetMode::NextStep, {{"max_steps", 5}});
              }),
              HasSubstr("unknown config key 'max_steps'; valid keys:"));
  EXPECT_THAT(error_message<ConfigError>([] {
                make_fish(1, AutoresetMode::NextStep, {{"max_episode_steps", "ten"}});
              }),
              HasSubstr("'max_episode_steps' = \"ten\" must be an integer"));
  EXPECT_THAT(error_message<ConfigError>([] {
                make_fish(1, AutoresetMode::NextStep, {{"max_episode_steps", 0}});
              }),
              HasSubstr("'max_episode_steps' = 0 is out of range [1, "));
  EXPECT_THAT(error_message<InvalidArgument>([] { parse_autoreset("Sometimes"); }),
              HasSubstr("autoreset mode 'Sometimes', expected NextStep, SameStep or Disabled"));
}

TEST(BadConfig, MalformedOrMissingMap) {
  const auto path = write_temp_file("bad.txt", "#####\n#S.G\n#####\n");
  EXPECT_THAT(error_message<FileError>([&] {
                make_fish(1, AutoresetMode::NextStep, {{"map", path}});
              }),
              HasSubstr(path + ":2:5: row has 4 cells, expected 5"));
  EXPECT_THAT(error_message<FileError>([] {
                make_fish(1, AutoresetMode::NextStep, {{"map", "missing_map.txt"}});
              }),
              HasSubstr("missing_map.txt: map file not found"));
}

}  // namespace
}  // namespace shoal
