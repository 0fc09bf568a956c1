// Google Benchmark micro-benchmarks, one per kernel. Compare runs with benchmark's
// tools/compare.py rather than against fixed times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "batch_envs/registry.h"
#include "core/aligned_buffer.h"
#include "core/parallel_for.h"
#include "core/rng.h"
#include "core/stream_copy.h"

namespace shoal {
namespace {

// One batch step of an env, actions fixed per call so that only the step is timed (the
// throughput harness behind `shoal bench` adds a policy). Args: envs, threads.
void env_step(benchmark::State& state, const std::string& id, const nlohmann::json& config) {
  MakeOptions options;
  options.num_envs = state.range(0);
  options.parallel = {static_cast<int>(state.range(1)), 0};
  options.config = config;
  auto env = make_env(id, options);
  env->reset(uint64_t{1});
  const auto n = static_cast<int64_t>(env->spec().num_actions);
  AlignedBuffer<int32_t> actions(options.num_envs);
  for (int64_t i = 0; i < options.num_envs; ++i) actions[i] = static_cast<int32_t>((i * 7) % n);
  for (auto _ : state) env->step(actions.span());
  state.SetItemsProcessed(state.iterations() * options.num_envs);
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * options.num_envs * env->spec().bytes_per_step));
}

// The kernel of every env (and each observation mode that changes the work).
const int kRegistered = [] {
  const std::vector<std::pair<std::string, nlohmann::json>> cases = {
      {"FishMaze-v0", {}},
      {"CartPole-v1", {}},
      {"MonsterKong-v0", {{"obs", "grid"}, {"action_repeat", 1}}},
      {"MonsterKong-v0", {{"obs", "pixels"}}},
      {"MnistGame-v0", {{"obs", "index"}}},
      {"MnistGame-v0", {{"obs", "pixels"}}},
  };
  for (const auto& [id, config] : cases) {
    const std::string name = "BM_Step/" + id + (config.empty() ? "" : "/" + config.dump());
    benchmark::RegisterBenchmark(name.c_str(), env_step, id, config)
        ->Args({16384, 1})
        ->Args({16384, 2})
        ->Args({65536, 2});
  }
  return 0;
}();

// The write-only ceiling of a pixel observation step: rows of 7,056 bytes (a 4 x 42 x 42 stack)
// streamed out of an L1-resident scratch with the Kong step's own streaming copy, over a batch
// of rows, nothing else done. The memory system's write rate depends on the footprint, so it is
// measured at the step's batch sizes. Args: rows, threads, and how many rows ahead the pages
// are prefetched as the step does (prefetch_pages; 0: not at all).
void BM_StreamRows(benchmark::State& state) {
  constexpr std::size_t kRow = 4 * 42 * 42;
  const int64_t rows = state.range(0);
  const ParallelConfig config{static_cast<int>(state.range(1)), 0, false};
  const int64_t ahead = state.range(2);
  AlignedBuffer<uint8_t> out(static_cast<std::size_t>(rows) * kRow);
  parallel_for(rows, config, [&](int64_t b, int64_t e) {
    std::fill(out.data() + b * kRow, out.data() + e * kRow, uint8_t{1});
  });
  for (auto _ : state) {
    parallel_for(rows, config, [&](int64_t b, int64_t e) {
      alignas(64) uint8_t scratch[kRow];
      std::fill(scratch, scratch + kRow, static_cast<uint8_t>(b));
      for (int64_t i = b; i < e; ++i) {
        if (ahead > 0)
          prefetch_pages(reinterpret_cast<std::uintptr_t>(out.data() + i * kRow) + ahead * kRow,
                         kRow);
        stream_copy(out.data() + i * kRow, scratch, kRow);
      }
      stream_fence();
    });
  }
  state.SetItemsProcessed(state.iterations() * rows);
  state.SetBytesProcessed(state.iterations() * rows * static_cast<int64_t>(kRow));
}
BENCHMARK(BM_StreamRows)->ArgsProduct({{16384, 65536}, {1, 2}, {0, 2}});

// Philox draws: 4 words per call.
void BM_PhiloxDraw(benchmark::State& state) {
  CounterRng rng(42, 0, 0);
  for (auto _ : state) benchmark::DoNotOptimize(rng.next4());
  state.SetItemsProcessed(state.iterations() * 4);
}
BENCHMARK(BM_PhiloxDraw);

}  // namespace
}  // namespace shoal

BENCHMARK_MAIN();
