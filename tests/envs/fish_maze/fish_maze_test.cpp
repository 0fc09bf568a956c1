// The SoA fish maze kernel against the scalar reference, step by step.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/error.h"
#include "envs/fish_maze/fish_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

// Thousands of envs, thousands of steps, every output of every env compared each step. Short
// episodes (time limit 22, a few steps over the shortest path) exercise truncation; the
// goal-seeking policy reaches the goal often.
void compare_with_reference(AutoresetMode mode, ParallelConfig parallel) {
  constexpr int64_t kEnvs = 2048;
  constexpr int kSteps = 1500;
  constexpr uint64_t kSeed = 99;
  const nlohmann::json config = {{"max_episode_steps", 22}};
  auto env = make_fish(kEnvs, mode, config, parallel);
  const MazeMap map = load_maze_map(find_map_file("fish_maze.txt"));
  std::vector<FishMazeReference> ref;
  ref.reserve(kEnvs);
  for (int64_t i = 0; i < kEnvs; ++i) ref.emplace_back(map, -1.0f, 100.0f, 22, mode);

  env->reset(kSeed);
  for (int64_t i = 0; i < kEnvs; ++i) {
    const auto want = ref[i].reset(kSeed + i);
    ASSERT_TRUE(same(batch_output(*env, i), want)) << "reset env " << i;
  }
  const NoisyGoalPolicy policy(map);
  std::vector<int32_t> actions(kEnvs);
  std::vector<uint8_t> ended(kEnvs);
  int64_t goals = 0, truncations = 0, errors = 0;
  for (int t = 1; t <= kSteps; ++t) {
    for (int64_t i = 0; i < kEnvs; ++i)
      actions[i] = policy.act(env->observation<int32_t>()[i], i, static_cast<uint32_t>(t));
    env->step(actions);
    bool any_ended = false;
    for (int64_t i = 0; i < kEnvs; ++i) {
      const auto want = ref[i].step(actions[i]);
      const auto got = batch_output(*env, i);
      ASSERT_TRUE(same(got, want)) << "step " << t << " env " << i << "\n got  " << describe(got)
                                   << "\n want " << describe(want);
      goals += want.terminated;
      truncations += want.truncated;
      if (want.terminated || want.truncated) errors += want.errors;
      ended[i] = want.terminated || want.truncated;
      any_ended |= ended[i];
    }
    // Disabled: the caller resets what ended, as a training loop would.
    if (mode == AutoresetMode::Disabled && any_ended) {
      env->reset_masked(ended);
      for (int64_t i = 0; i < kEnvs; ++i)
        if (ended[i]) {
          ASSERT_TRUE(same(batch_output(*env, i), ref[i].reset_next_episode()));
        }
    }
  }
  // The comparison covered every kind of event.
  EXPECT_GT(goals, 1000);
  EXPECT_GT(truncations, 1000);
  EXPECT_GT(errors, 1000);
}

TEST(FishMaze, MatchesReferenceNextStep) {
  compare_with_reference(AutoresetMode::NextStep, {1, 0, false});
}
TEST(FishMaze, MatchesReferenceSameStep) {
  compare_with_reference(AutoresetMode::SameStep, {2, 0, false});
}
TEST(FishMaze, MatchesReferenceDisabled) {
  compare_with_reference(AutoresetMode::Disabled, {2, 300, false});
}

// Spec facts derived from the map.
TEST(FishMaze, SpecDescribesArrays) {
  auto env = make_fish(3, AutoresetMode::NextStep);
  const auto& spec = env->spec();
  EXPECT_EQ(spec.id, "FishMaze-v0");
  EXPECT_EQ(spec.num_actions, 4);
  EXPECT_EQ(spec.max_episode_steps, 1000);
  EXPECT_EQ(spec.observation.dtype, DType::Int32);
  EXPECT_EQ(spec.observation.high, 99);
  EXPECT_EQ(spec.config["goal_reward"], 100.0);
  EXPECT_EQ(spec.info_keys, std::vector<std::string>{"errors"});
}

// Reset draws the four start states about equally often.
TEST(FishMaze, ResetDrawsAllStarts) {
  auto env = make_fish(4000, AutoresetMode::NextStep);
  env->reset(uint64_t{5});
  std::map<int32_t, int> count;
  for (int32_t c : env->observation<int32_t>()) ++count[c];
  ASSERT_EQ(count.size(), 4u);
  for (const auto& [cell, k] : count) EXPECT_NEAR(k, 1000, 150) << cell;
}

TEST(FishMaze, StartCellsNarrowTheDraw) {
  auto all = make_fish(64, AutoresetMode::NextStep);
  all->reset(uint64_t{5});
  std::set<int32_t> starts(all->observation<int32_t>().begin(), all->observation<int32_t>().end());
  ASSERT_EQ(starts.size(), 4u);
  const std::vector<int32_t> two(std::next(starts.begin(), 2), starts.end());
  auto env = make_fish(500, AutoresetMode::NextStep, {{"start_cells", two}});
  env->reset(uint64_t{5});
  std::set<int32_t> seen(env->observation<int32_t>().begin(), env->observation<int32_t>().end());
  EXPECT_EQ(seen, std::set<int32_t>(two.begin(), two.end()));
  const auto msg = error_message<ConfigError>([&] {
    make_fish(1, AutoresetMode::NextStep, {{"start_cells", {0}}});
  });
  EXPECT_NE(msg.find("config key 'start_cells' = [0]: 0 is not a start state of"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("its start states are"), std::string::npos) << msg;
  const auto type = error_message<ConfigError>([&] {
    make_fish(1, AutoresetMode::NextStep, {{"start_cells", 12}});
  });
  EXPECT_NE(type.find("'start_cells'"), std::string::npos) << type;
}

}  // namespace
}  // namespace shoal
