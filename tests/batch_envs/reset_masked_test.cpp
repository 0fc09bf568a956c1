// reset_masked with seeds, as gymnasium's SyncVectorEnv.reset(seed=..., options={"reset_mask"}):
// only masked envs reset; an int seed gives env i the seed seed + i, a list one seed per env,
// and an empty entry keeps that env's own stream. CartPole is used because its start state
// depends on the seed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <vector>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
using ::testing::HasSubstr;
constexpr int64_t kEnvs = 6;
constexpr std::size_t kRow = 4;  // CartPole: x, x_dot, theta, theta_dot

std::unique_ptr<BatchEnv> cartpole(AutoresetMode mode = AutoresetMode::NextStep) {
  MakeOptions options;
  options.num_envs = kEnvs;
  options.autoreset = mode;
  return make_env("CartPole-v1", options);
}

std::vector<float> row(const BatchEnv& env, int64_t i) {
  const auto obs = env.observation<float>();
  return {obs.begin() + i * kRow, obs.begin() + (i + 1) * kRow};
}

std::vector<std::byte> all_bytes(const BatchEnv& env) {
  const auto b = env.observation_bytes();
  return {b.begin(), b.end()};
}

void step_all(BatchEnv& env, int32_t action) { env.step(std::vector<int32_t>(kEnvs, action)); }

TEST(ResetMasked, IntSeedGivesMaskedEnvSeedPlusIndexAndKeepsTheOthers) {
  auto env = cartpole();
  env->reset(uint64_t{100});
  step_all(*env, 1);
  step_all(*env, 0);
  const auto before = all_bytes(*env);
  const std::vector<uint8_t> mask = {0, 1, 0, 0, 1, 0};
  env->reset_masked(mask, uint64_t{7});

  // A fresh batch reset with 7 starts env i from seed 7 + i: the masked rows must equal it.
  auto fresh = cartpole();
  fresh->reset(uint64_t{7});
  for (int64_t i = 0; i < kEnvs; ++i) {
    if (mask[i]) {
      EXPECT_EQ(row(*env, i), row(*fresh, i)) << i;
      EXPECT_EQ(env->episode_length()[i], 0);
    } else {
      EXPECT_EQ(std::memcmp(row(*env, i).data(), before.data() + i * kRow * 4, kRow * 4), 0) << i;
      EXPECT_EQ(env->episode_length()[i], 2);
    }
  }
  // Stepped on, a masked env runs exactly as in the fresh batch (same seed, episode 0).
  step_all(*env, 1);
  step_all(*fresh, 1);
  EXPECT_EQ(row(*env, 1), row(*fresh, 1));
  EXPECT_EQ(row(*env, 4), row(*fresh, 4));
}

TEST(ResetMasked, SeedListWithKeepEntries) {
  auto env = cartpole();
  env->reset(uint64_t{100});
  step_all(*env, 1);
  const std::vector<uint8_t> mask = {1, 1, 1, 0, 0, 0};
  const std::vector<std::optional<uint64_t>> seeds = {uint64_t{50}, std::nullopt, uint64_t{52},
                                                      uint64_t{53}, std::nullopt, uint64_t{55}};
  env->reset_masked(mask, seeds);

  auto fresh = cartpole();
  fresh->reset(uint64_t{50});  // env 0 -> 50, env 2 -> 52
  EXPECT_EQ(row(*env, 0), row(*fresh, 0));
  EXPECT_EQ(row(*env, 2), row(*fresh, 2));
  // Env 1 kept its own stream: the same start as a reset_masked without seeds on a twin.
  auto twin = cartpole();
  twin->reset(uint64_t{100});
  step_all(*twin, 1);
  twin->reset_masked(std::vector<uint8_t>{0, 1, 0, 0, 0, 0});
  EXPECT_EQ(row(*env, 1), row(*twin, 1));
  // ... which is a new episode, not the first one again.
  auto first = cartpole();
  first->reset(uint64_t{100});
  EXPECT_NE(row(*env, 1), row(*first, 1));
  // Unmasked envs with a seed in the list are not reset.
  EXPECT_EQ(row(*env, 3), row(*twin, 3));
  EXPECT_EQ(env->episode_length()[3], 1);
}

TEST(ResetMasked, OwnStreamResetMatchesTheAutoresetOfTheNextEpisode) {
  // Keeping the stream means "the env's next episode": the same start NextStep's autoreset
  // gives it after its first episode ends.
  auto env = cartpole();
  env->reset(uint64_t{9});
  env->reset_masked(std::vector<uint8_t>(kEnvs, 1), std::vector<std::optional<uint64_t>>(kEnvs));
  auto run = cartpole();
  run->reset(uint64_t{9});
  std::vector<bool> seen(kEnvs, false);
  for (int t = 0; t < 500; ++t) {
    std::vector<uint8_t> ended(run->terminated().begin(), run->terminated().end());
    for (int64_t i = 0; i < kEnvs; ++i) ended[i] |= run->truncated()[i];
    step_all(*run, 1);
    for (int64_t i = 0; i < kEnvs; ++i)
      if (ended[i] && !seen[i]) {
        seen[i] = true;
        EXPECT_EQ(row(*env, i), row(*run, i)) << i;
      }
  }
  for (int64_t i = 0; i < kEnvs; ++i) EXPECT_TRUE(seen[i]) << i;
}

TEST(ResetMasked, BadArgumentsResetNothing) {
  auto env = cartpole(AutoresetMode::SameStep);
  env->reset(uint64_t{3});
  step_all(*env, 0);
  const auto before = all_bytes(*env);
  const std::vector<int32_t> lengths(env->episode_length().begin(), env->episode_length().end());
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env->reset_masked(std::vector<uint8_t>{1, 0, 1}, uint64_t{5});
              }),
              HasSubstr("reset mask has length 3, expected num_envs = 6"));
  EXPECT_THAT(error_message<InvalidArgument>([&] {
                env->reset_masked(std::vector<uint8_t>(kEnvs, 1),
                                  std::vector<std::optional<uint64_t>>(4, uint64_t{1}));
              }),
              HasSubstr("seeds has length 4, expected num_envs = 6"));
  EXPECT_EQ(all_bytes(*env), before);
  EXPECT_EQ(std::vector<int32_t>(env->episode_length().begin(), env->episode_length().end()),
            lengths);
  auto unreset = cartpole();
  EXPECT_THAT(error_message<InvalidArgument>(
                  [&] { unreset->reset_masked(std::vector<uint8_t>(kEnvs, 1), uint64_t{0}); }),
              HasSubstr("reset_masked before the first reset(seed)"));
}

// A real allocation failure. Under AddressSanitizer the asan test preset sets
// allocator_may_return_null=1 (CMakePresets.json), so that an impossible size fails as it does
// without it instead of aborting the process.
TEST(ResetMasked, NumEnvsTooLargeNamesTheBytesNeeded) {
  MakeOptions options;
  options.num_envs = int64_t{1} << 40;
  const auto msg = error_message<AllocationError>([&] { make_env("FishMaze-v0", options); });
  EXPECT_THAT(msg, HasSubstr("FishMaze-v0: a batch of 1099511627776 envs needs"));
  EXPECT_THAT(msg, HasSubstr("could not be allocated"));
  // At least the runner's own columns: seed 8, episode 4, pending 1, reward 4, terminated 1,
  // truncated 1, return 4, length 4, final mask 1 = 28 bytes per env.
  const auto at = msg.find("needs ") + 6;
  EXPECT_GE(std::stoull(msg.substr(at)), 28ull << 40) << msg;
}

}  // namespace
}  // namespace shoal
