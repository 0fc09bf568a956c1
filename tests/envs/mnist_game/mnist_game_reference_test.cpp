// The SoA MNIST game kernel against the scalar reference, bit for bit, in every autoreset mode;
// and bit-identical results for any thread count, chunk size and batch split.
#include "envs/mnist_game/mnist_game_reference.h"

#include <gtest/gtest.h>

#include <cstring>

#include "envs/mnist_game/mnist_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

MnistOutput batch_output(const BatchEnv& env, int64_t i) {
  MnistOutput out;
  out.digit = env.info("digit")[i];
  out.image = env.info("image")[i];
  out.goal = env.info("goal_digit")[i];
  out.goal_image = env.info("goal_image")[i];
  out.reward = env.reward()[i];
  out.terminated = env.terminated()[i];
  out.truncated = env.truncated()[i];
  out.episode_return = env.episode_return()[i];
  out.episode_length = env.episode_length()[i];
  out.has_final_obs = !env.final_mask().empty() && env.final_mask()[i];
  if (out.has_final_obs)
    out.final_image = reinterpret_cast<const int32_t*>(env.final_observation_bytes().data())[i];
  return out;
}

bool same(const MnistOutput& a, const MnistOutput& b) {
  return a.digit == b.digit && a.image == b.image && a.goal == b.goal &&
         a.goal_image == b.goal_image && a.reward == b.reward && a.terminated == b.terminated &&
         a.truncated == b.truncated && a.episode_return == b.episode_return &&
         a.episode_length == b.episode_length && a.has_final_obs == b.has_final_obs &&
         (!a.has_final_obs || a.final_image == b.final_image);
}

std::string describe(const MnistOutput& o) {
  return "digit " + std::to_string(o.digit) + " image " + std::to_string(o.image) + " goal " +
         std::to_string(o.goal) + "/" + std::to_string(o.goal_image) + " r " +
         std::to_string(o.reward) + " term " + std::to_string(o.terminated) + " trunc " +
         std::to_string(o.truncated) + " ret " + std::to_string(o.episode_return) + " len " +
         std::to_string(o.episode_length) + " final " + std::to_string(o.has_final_obs) + "/" +
         std::to_string(o.final_image);
}

struct Game {
  std::string ops_config;
  std::vector<std::string> ops;
  std::vector<int32_t> targets;
};

const Game kGames[] = {
    {"linear", {"-1", "+1"}, {0}},
    {"complex", {"+0", "+1", "*2", "*3"}, {0}},
    {"+3,-2,*7", {"+3", "-2", "*7"}, {4, 9, 0}},
};

// Index mode, so the observation is the image id the reference reports; a short time limit so
// that truncation, termination and their coincidence all occur.
TEST(MnistGameReference, KernelMatchesReferenceInEveryAutoresetMode) {
  const MnistSet set = make_fixture_set();
  const std::string dir = write_fixture_dir(set);
  constexpr int64_t kN = 97;
  constexpr int kSteps = 120;
  constexpr int32_t kMaxSteps = 6;
  for (const Game& game : kGames) {
    for (auto mode : {AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled}) {
      auto env = make_mnist(kN,
                            {{"data_dir", dir},
                             {"obs", "index"},
                             {"ops", game.ops_config},
                             {"targets", game.targets},
                             {"max_episode_steps", kMaxSteps}},
                            mode, {2, 16});
      std::vector<MnistGameReference> refs;
      for (int64_t i = 0; i < kN; ++i)
        refs.emplace_back(set, game.ops, game.targets, kMaxSteps, mode);
      env->reset(uint64_t{500});
      for (int64_t i = 0; i < kN; ++i) {
        const auto want = refs[i].reset(500 + i);
        ASSERT_TRUE(same(batch_output(*env, i), want)) << "reset env " << i;
        ASSERT_EQ(env->observation<int32_t>()[i], want.image);
        ASSERT_EQ(env->output<int32_t>("goal")[i], want.goal_image);
      }
      std::vector<int32_t> actions(kN);
      std::vector<uint8_t> mask(kN);
      for (int t = 1; t <= kSteps; ++t) {
        // Disabled: the caller resets ended envs with a mask, as a training loop would.
        if (mode == AutoresetMode::Disabled) {
          bool any = false;
          for (int64_t i = 0; i < kN; ++i) {
            mask[i] = env->terminated()[i] | env->truncated()[i];
            any |= mask[i] != 0;
          }
          if (any) {
            env->reset_masked(mask);
            for (int64_t i = 0; i < kN; ++i)
              if (mask[i]) refs[i].reset_next_episode();
          }
        }
        for (int64_t i = 0; i < kN; ++i)
          actions[i] = random_action(i, t, static_cast<int32_t>(game.ops.size()));
        env->step(actions);
        for (int64_t i = 0; i < kN; ++i) {
          const auto want = refs[i].step(actions[i]);
          const auto got = batch_output(*env, i);
          ASSERT_TRUE(same(got, want))
              << game.ops_config << " " << autoreset_name(mode) << " env " << i << " step " << t
              << "\n got  " << describe(got) << "\n want " << describe(want);
          ASSERT_EQ(env->observation<int32_t>()[i], want.image);
          ASSERT_EQ(env->output<int32_t>("goal")[i], want.goal_image);
        }
      }
    }
  }
}

// A 64-bit digest of every output of every step (pixels mode, so the image copies are covered
// too): a multiply-xor over 8-byte words, order-sensitive, so any differing byte changes it
// with overwhelming probability. (Storing the raw bytes would take hundreds of MB.)
struct Digest {
  uint64_t h = 0x9E3779B97F4A7C15ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (std::size_t k = 0; k < n; k += 8) {
      uint64_t w = 0;
      std::memcpy(&w, p + k, std::min<std::size_t>(8, n - k));
      h = (h ^ w) * 0xff51afd7ed558ccdull;
      h ^= h >> 29;
    }
  }
};

uint64_t trace(const std::string& dir, int64_t n, uint64_t seed, ParallelConfig parallel,
               AutoresetMode mode, int steps = 100) {
  auto env = make_mnist(n, {{"data_dir", dir}, {"ops", "complex"}, {"max_episode_steps", 9}}, mode,
                        parallel);
  env->reset(seed);
  Digest digest;
  auto add = [&](auto span) { digest.add(span.data(), span.size_bytes()); };
  std::vector<int32_t> actions(n);
  for (int t = 1; t <= steps; ++t) {
    for (int64_t i = 0; i < n; ++i) actions[i] = random_action(i, t, 4);
    env->step(actions);
    add(env->observation_bytes());
    add(env->output_bytes("goal"));
    add(env->reward());
    add(env->terminated());
    add(env->truncated());
    add(env->episode_return());
    add(env->episode_length());
    add(env->info("digit"));
    if (mode == AutoresetMode::SameStep) {
      add(env->final_mask());
      add(env->final_observation_bytes());
    }
  }
  return digest.h;
}

TEST(MnistGameDeterminism, ThreadsAndChunksDoNotChangeResults) {
  const std::string dir = write_fixture_dir();
  for (auto mode : {AutoresetMode::NextStep, AutoresetMode::SameStep}) {
    const auto base = trace(dir, 600, 11, {1, 0, false}, mode);
    for (ParallelConfig p : {ParallelConfig{2, 0, false}, ParallelConfig{2, 1, false},
                             ParallelConfig{2, 333, false}, ParallelConfig{1, 64, false}})
      EXPECT_EQ(trace(dir, 600, 11, p, mode), base)
          << autoreset_name(mode) << " threads " << p.threads << " chunk " << p.chunk;
  }
}

TEST(MnistGameDeterminism, BatchSplitReproducesTheSameRuns) {
  const std::string dir = write_fixture_dir();
  constexpr int64_t kN = 600;
  // Same actions for the same global env index; pixels, flags and lengths compared per row.
  auto a = make_mnist(kN, {{"data_dir", dir}, {"ops", "complex"}}, AutoresetMode::NextStep,
                      {2, 0, false});
  auto b = make_mnist(kN / 2, {{"data_dir", dir}, {"ops", "complex"}});
  auto c = make_mnist(kN / 2, {{"data_dir", dir}, {"ops", "complex"}});
  a->reset(uint64_t{40});
  b->reset(uint64_t{40});
  c->reset(uint64_t{40 + kN / 2});
  std::vector<int32_t> aa(kN), ab(kN / 2), ac(kN / 2);
  for (int t = 1; t <= 200; ++t) {
    for (int64_t i = 0; i < kN; ++i) aa[i] = random_action(i, t, 4);
    std::copy(aa.begin(), aa.begin() + kN / 2, ab.begin());
    std::copy(aa.begin() + kN / 2, aa.end(), ac.begin());
    a->step(aa);
    b->step(ab);
    c->step(ac);
    const auto pa = a->observation_bytes(), pb = b->observation_bytes(),
               pc = c->observation_bytes();
    ASSERT_EQ(std::memcmp(pa.data(), pb.data(), pb.size()), 0) << "step " << t;
    ASSERT_EQ(std::memcmp(pa.data() + pb.size(), pc.data(), pc.size()), 0) << "step " << t;
    for (int64_t i = 0; i < kN / 2; ++i) {
      ASSERT_EQ(a->episode_length()[i], b->episode_length()[i]);
      ASSERT_EQ(a->episode_length()[kN / 2 + i], c->episode_length()[i]);
      ASSERT_EQ(a->terminated()[i], b->terminated()[i]);
      ASSERT_EQ(a->terminated()[kN / 2 + i], c->terminated()[i]);
      ASSERT_EQ(a->output<uint8_t>("goal")[i * 784], b->output<uint8_t>("goal")[i * 784]);
    }
  }
}

}  // namespace
}  // namespace shoal
