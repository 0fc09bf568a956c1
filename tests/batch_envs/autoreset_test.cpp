// Each autoreset mode, step by step, on a corridor where everything is predictable:
//   #####
//   #DS.G     cells 6 (D), 7 (S), 8 (.), 9 (G)
//   #####
// East twice from S reaches the goal: rewards -1, then +100.
#include <gtest/gtest.h>

#include "core/error.h"
#include "envs/fish_maze/fish_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
constexpr int32_t kN = 0, kE = 1, kW = 3;
constexpr int32_t kDead = 6, kStart = 7, kMid = 8, kGoal = 9;

std::unique_ptr<BatchEnv> corridor(int64_t n, AutoresetMode mode, int max_steps = 100) {
  const auto path = write_temp_file("corridor.txt", "#####\n#DS.G\n#####\n");
  return make_fish(n, mode, {{"map", path}, {"max_episode_steps", max_steps}});
}

TEST(Autoreset, NextStepReturnsTerminalObsThenResets) {
  auto env = corridor(1, AutoresetMode::NextStep);
  env->reset(uint64_t{0});
  EXPECT_EQ(env->observation<int32_t>()[0], kStart);
  env->step(std::vector<int32_t>{kE});
  EXPECT_EQ(env->observation<int32_t>()[0], kMid);
  EXPECT_EQ(env->reward()[0], -1.0f);
  EXPECT_FALSE(env->terminated()[0]);

  // Terminal step: terminal obs, real reward and flags, episode totals.
  env->step(std::vector<int32_t>{kE});
  EXPECT_EQ(env->observation<int32_t>()[0], kGoal);
  EXPECT_EQ(env->reward()[0], 100.0f);
  EXPECT_TRUE(env->terminated()[0]);
  EXPECT_FALSE(env->truncated()[0]);
  EXPECT_EQ(env->episode_return()[0], 99.0f);
  EXPECT_EQ(env->episode_length()[0], 2);

  // Next step: reset, action ignored (W would not reach the start), reward 0, flags false.
  env->step(std::vector<int32_t>{kW});
  EXPECT_EQ(env->observation<int32_t>()[0], kStart);
  EXPECT_EQ(env->reward()[0], 0.0f);
  EXPECT_FALSE(env->terminated()[0]);
  EXPECT_FALSE(env->truncated()[0]);
  EXPECT_EQ(env->episode_return()[0], 0.0f);
  EXPECT_EQ(env->episode_length()[0], 0);
  EXPECT_TRUE(env->final_observation_bytes().empty());

  // And the new episode runs normally.
  env->step(std::vector<int32_t>{kE});
  EXPECT_EQ(env->observation<int32_t>()[0], kMid);
  EXPECT_EQ(env->episode_length()[0], 1);
}

TEST(Autoreset, SameStepResetsInsideTheTerminalStep) {
  auto env = corridor(1, AutoresetMode::SameStep);
  env->reset(uint64_t{0});
  env->step(std::vector<int32_t>{kE});
  EXPECT_FALSE(env->final_mask()[0]);
  env->step(std::vector<int32_t>{kE});
  // Obs is already the reset obs; the terminal obs is in final_observation.
  EXPECT_EQ(env->observation<int32_t>()[0], kStart);
  EXPECT_TRUE(env->terminated()[0]);
  EXPECT_EQ(env->reward()[0], 100.0f);
  EXPECT_TRUE(env->final_mask()[0]);
  EXPECT_EQ(reinterpret_cast<const int32_t*>(env->final_observation_bytes().data())[0], kGoal);
  EXPECT_EQ(env->episode_return()[0], 99.0f);
  EXPECT_EQ(env->episode_length()[0], 2);
  // The following step is the first of the new episode; the action is used.
  env->step(std::vector<int32_t>{kE});
  EXPECT_EQ(env->observation<int32_t>()[0], kMid);
  EXPECT_FALSE(env->final_mask()[0]);
  EXPECT_FALSE(env->terminated()[0]);
  EXPECT_EQ(env->reward()[0], -1.0f);
  EXPECT_EQ(env->episode_length()[0], 1);
  EXPECT_EQ(env->episode_return()[0], -1.0f);
}

TEST(Autoreset, DisabledRefusesFinishedEnvsUntilReset) {
  auto env = corridor(2, AutoresetMode::Disabled);
  env->reset(uint64_t{0});
  env->step(std::vector<int32_t>{kE, kN});
  env->step(std::vector<int32_t>{kE, kN});
  EXPECT_TRUE(env->terminated()[0]);
  EXPECT_EQ(env->observation<int32_t>()[0], kGoal);
  const auto msg = error_message<InvalidArgument>([&] { env->step(std::vector<int32_t>{kN, kN}); });
  EXPECT_NE(msg.find("env 0 has finished its episode and autoreset is Disabled"), std::string::npos)
      << msg;
  // The rejected call changed nothing.
  EXPECT_EQ(env->observation<int32_t>()[0], kGoal);
  EXPECT_EQ(env->episode_length()[1], 2);
  env->reset_masked(std::vector<uint8_t>{1, 0});
  EXPECT_EQ(env->observation<int32_t>()[0], kStart);
  EXPECT_EQ(env->episode_length()[0], 0);
  EXPECT_EQ(env->episode_length()[1], 2);
  env->step(std::vector<int32_t>{kE, kN});
  EXPECT_EQ(env->observation<int32_t>()[0], kMid);
  EXPECT_EQ(env->episode_length()[1], 3);
}

TEST(Autoreset, TerminationOnTheTimeLimitSetsBothFlags) {
  auto env = corridor(1, AutoresetMode::NextStep, /*max_steps=*/2);
  env->reset(uint64_t{0});
  env->step(std::vector<int32_t>{kE});
  EXPECT_FALSE(env->truncated()[0]);
  env->step(std::vector<int32_t>{kE});
  EXPECT_TRUE(env->terminated()[0]);
  EXPECT_TRUE(env->truncated()[0]);
}

TEST(Autoreset, TimeLimitAloneTruncates) {
  auto env = corridor(1, AutoresetMode::NextStep, /*max_steps=*/3);
  env->reset(uint64_t{0});
  for (int t = 0; t < 3; ++t) env->step(std::vector<int32_t>{kN});
  EXPECT_FALSE(env->terminated()[0]);
  EXPECT_TRUE(env->truncated()[0]);
  EXPECT_EQ(env->episode_return()[0], -3.0f);
  env->step(std::vector<int32_t>{kN});
  EXPECT_FALSE(env->truncated()[0]);
  EXPECT_EQ(env->episode_length()[0], 0);
}

// Errors: entering the dead end from the main path counts; leaving it does not.
TEST(Autoreset, ErrorsAreCountedPerEpisode) {
  auto env = corridor(1, AutoresetMode::NextStep);
  env->reset(uint64_t{0});
  const std::vector<int32_t> moves = {kW, kE, kW, kW, kE, kE, kE};
  const std::vector<int32_t> want_cell = {kDead, kStart, kDead, kDead, kStart, kMid, kGoal};
  const std::vector<int32_t> want_errors = {1, 1, 2, 2, 2, 2, 2};
  for (std::size_t t = 0; t < moves.size(); ++t) {
    env->step(std::vector<int32_t>{moves[t]});
    EXPECT_EQ(env->observation<int32_t>()[0], want_cell[t]) << t;
    EXPECT_EQ(env->info("errors")[0], want_errors[t]) << t;
  }
  EXPECT_TRUE(env->terminated()[0]);
  env->step(std::vector<int32_t>{kE});
  EXPECT_EQ(env->info("errors")[0], 0);
}

// reset_masked resets only the masked envs; an unmasked env that just ended still autoresets.
TEST(Autoreset, PartialResetKeepsOtherEnvs) {
  auto env = corridor(3, AutoresetMode::NextStep);
  env->reset(uint64_t{0});
  env->step(std::vector<int32_t>{kE, kE, kE});
  env->step(std::vector<int32_t>{kE, kE, kW});
  ASSERT_TRUE(env->terminated()[0]);
  ASSERT_TRUE(env->terminated()[1]);
  env->reset_masked(std::vector<uint8_t>{1, 0, 0});
  EXPECT_EQ(env->observation<int32_t>()[0], kStart);
  EXPECT_FALSE(env->terminated()[0]);
  EXPECT_EQ(env->observation<int32_t>()[1], kGoal);  // untouched, still showing its end
  EXPECT_TRUE(env->terminated()[1]);
  EXPECT_EQ(env->observation<int32_t>()[2], kStart);
  EXPECT_EQ(env->episode_length()[2], 2);
  env->step(std::vector<int32_t>{kE, kE, kE});
  EXPECT_EQ(env->observation<int32_t>()[0], kMid);    // stepped normally
  EXPECT_EQ(env->observation<int32_t>()[1], kStart);  // autoreset, action ignored
  EXPECT_EQ(env->reward()[1], 0.0f);
  EXPECT_EQ(env->observation<int32_t>()[2], kMid);
  EXPECT_EQ(env->episode_length()[2], 3);
}

}  // namespace
}  // namespace shoal
