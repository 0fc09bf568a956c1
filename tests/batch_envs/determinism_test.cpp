// Bit-identical runs for any thread count, chunk size and batch split (docs/engine.md's engine contract
// (Seeding)).
#include <gtest/gtest.h>

#include <cstring>

#include "envs/fish_maze/fish_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

// Every output of every step, in order, as raw bytes.
struct Trace {
  std::vector<uint8_t> bytes;
  template <class T>
  void add(std::span<const T> s, int64_t begin, int64_t end) {
    const auto* p = reinterpret_cast<const uint8_t*>(s.data() + begin);
    bytes.insert(bytes.end(), p, p + (end - begin) * sizeof(T));
  }
};

// Runs envs [0, n) of a batch with `seed`, recording envs [begin, end) of the outputs. Actions
// depend on the env's global index (offset + i) so split batches see the same actions.
Trace run(int64_t n, uint64_t seed, ParallelConfig parallel, AutoresetMode mode, int64_t offset = 0,
          int steps = 400) {
  auto env = make_fish(n, mode, {{"max_episode_steps", 50}}, parallel);
  const MazeMap map = load_maze_map(find_map_file("fish_maze.txt"));
  const NoisyGoalPolicy policy(map);
  env->reset(seed);
  Trace trace;
  std::vector<int32_t> actions(n);
  for (int t = 1; t <= steps; ++t) {
    for (int64_t i = 0; i < n; ++i)
      actions[i] = policy.act(env->observation<int32_t>()[i], offset + i, static_cast<uint32_t>(t));
    env->step(actions);
    trace.add(env->observation<int32_t>(), 0, n);
    trace.add(env->reward(), 0, n);
    trace.add(env->terminated(), 0, n);
    trace.add(env->truncated(), 0, n);
    trace.add(env->episode_return(), 0, n);
    trace.add(env->episode_length(), 0, n);
    trace.add(env->info("errors"), 0, n);
    if (mode == AutoresetMode::SameStep) {
      trace.add(env->final_mask(), 0, n);
      trace.add(env->final_observation_bytes(), 0, n * 4);
    }
  }
  return trace;
}

TEST(Determinism, ThreadsAndChunksDoNotChangeResults) {
  for (auto mode : {AutoresetMode::NextStep, AutoresetMode::SameStep}) {
    const auto base = run(5000, 7, {1, 0, false}, mode);
    for (ParallelConfig p :
         {ParallelConfig{2, 0, false}, ParallelConfig{2, 1, false}, ParallelConfig{2, 333, false},
          ParallelConfig{1, 64, false}, ParallelConfig{3, 1000, false}, ParallelConfig{2, 0, true}})
      EXPECT_TRUE(run(5000, 7, p, mode).bytes == base.bytes)
          << autoreset_name(mode) << " threads " << p.threads << " chunk " << p.chunk;
  }
}

TEST(Determinism, SameSeedSameRunDifferentSeedDifferentRun) {
  const auto a = run(256, 1, {2, 0, false}, AutoresetMode::NextStep);
  EXPECT_TRUE(run(256, 1, {2, 0, false}, AutoresetMode::NextStep).bytes == a.bytes);
  EXPECT_FALSE(run(256, 2, {2, 0, false}, AutoresetMode::NextStep).bytes == a.bytes);
}

// Envs 0..N-1 with seed s behave exactly like two batches with seeds s and s + N/2.
TEST(Determinism, BatchSplitReproducesTheSameRuns) {
  constexpr int64_t kN = 1000;
  constexpr int kSteps = 300;
  auto whole = make_fish(kN, AutoresetMode::NextStep, {{"max_episode_steps", 50}}, {2, 0, false});
  auto first = make_fish(kN / 2, AutoresetMode::NextStep, {{"max_episode_steps", 50}});
  auto second = make_fish(kN / 2, AutoresetMode::NextStep, {{"max_episode_steps", 50}});
  const MazeMap map = load_maze_map(find_map_file("fish_maze.txt"));
  const NoisyGoalPolicy policy(map);
  whole->reset(uint64_t{40});
  first->reset(uint64_t{40});
  second->reset(uint64_t{40 + kN / 2});
  std::vector<int32_t> a(kN), a1(kN / 2), a2(kN / 2);
  for (int t = 1; t <= kSteps; ++t) {
    for (int64_t i = 0; i < kN; ++i)
      a[i] = policy.act(whole->observation<int32_t>()[i], i, static_cast<uint32_t>(t));
    std::copy(a.begin(), a.begin() + kN / 2, a1.begin());
    std::copy(a.begin() + kN / 2, a.end(), a2.begin());
    whole->step(a);
    first->step(a1);
    second->step(a2);
    for (int64_t i = 0; i < kN; ++i) {
      const auto& part = i < kN / 2 ? *first : *second;
      ASSERT_TRUE(same(batch_output(*whole, i), batch_output(part, i % (kN / 2))))
          << "step " << t << " env " << i;
    }
  }
}

// An explicit seed list equals seed + i.
TEST(Determinism, SeedListMatchesBaseSeed) {
  auto a = make_fish(10, AutoresetMode::NextStep);
  auto b = make_fish(10, AutoresetMode::NextStep);
  a->reset(uint64_t{1000});
  std::vector<uint64_t> seeds(10);
  for (int i = 0; i < 10; ++i) seeds[i] = 1000 + i;
  b->reset(seeds);
  EXPECT_TRUE(std::equal(a->observation<int32_t>().begin(), a->observation<int32_t>().end(),
                         b->observation<int32_t>().begin()));
}

}  // namespace
}  // namespace shoal
