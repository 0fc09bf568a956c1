// Google Benchmark micro-benchmarks, one per kernel. Compare runs with benchmark's
// tools/compare.py rather than against fixed times.
#include <benchmark/benchmark.h>

#include "batch_envs/registry.h"
#include "kernels/aligned_buffer.h"
#include "kernels/rng.h"

namespace shoal {
namespace {

// Fish maze step, actions fixed per call so that only the step is timed. Args: envs, threads.
void BM_FishMazeStep(benchmark::State& state) {
  MakeOptions options;
  options.num_envs = state.range(0);
  options.parallel = {static_cast<int>(state.range(1)), 0};
  auto env = make_env("FishMaze-v0", options);
  env->reset(uint64_t{1});
  AlignedBuffer<int32_t> actions(options.num_envs);
  for (int64_t i = 0; i < options.num_envs; ++i) actions[i] = static_cast<int32_t>((i * 7) % 4);
  for (auto _ : state) env->step(actions.span());
  state.SetItemsProcessed(state.iterations() * options.num_envs);
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * options.num_envs * env->spec().bytes_per_step));
}
BENCHMARK(BM_FishMazeStep)->Args({16384, 1})->Args({16384, 2})->Args({65536, 1})->Args({65536, 2});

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
