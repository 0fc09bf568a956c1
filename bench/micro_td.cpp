// Google Benchmark micro-benchmarks of the TD(lambda) learners (part of shoal_micro_bench).
#include <benchmark/benchmark.h>

#include <vector>

#include "core/rng.h"
#include "learners/nexting/td_agent_batch.h"
#include "learners/nexting/td_shared.h"

namespace shoal {
namespace {

// Tabular agents (one-hot, 25 features, the six seed timescales). Args: agents, threads.
void BM_TdAgentBatchTabular(benchmark::State& state) {
  TdConfig c;
  c.num_features = 25;
  const int64_t A = state.range(0);
  TdAgentBatch batch(c, A);
  std::vector<int32_t> s(A), s_next(A);
  for (int64_t i = 0; i < A; ++i) {
    s[i] = static_cast<int32_t>(i % 25);
    s_next[i] = static_cast<int32_t>((i * 7 + 1) % 25);
  }
  const std::vector<float> r(A, -1.0f);
  const std::vector<TdTransition> kind(A, TdTransition::Continue);
  const ParallelConfig parallel{static_cast<int>(state.range(1)), 0};
  for (auto _ : state) batch.update(s, r, s_next, kind, parallel);
  const int64_t floats = A * c.num_predictions() * c.num_features;
  state.SetItemsProcessed(state.iterations() * A);
  state.SetBytesProcessed(state.iterations() * floats * 16);
}
BENCHMARK(BM_TdAgentBatchTabular)
    ->Args({4096, 1})
    ->Args({4096, 2})
    ->Args({16384, 2})
    ->UseRealTime();

// Shared weights at Modayil's scale: 6001 features, 458 active, P predictions over 4
// timescales. Args: predictions, threads. Bytes: every weight read and written.
void BM_TdSharedModayil(benchmark::State& state) {
  TdConfig c;
  const int64_t P = state.range(0);
  const float g[4] = {0.0f, 0.8f, 0.95f, 0.9875f};
  c.gammas.resize(P);
  for (int64_t p = 0; p < P; ++p) c.gammas[p] = g[p % 4];
  c.alpha = 0.1f / 458;
  c.num_features = 6001;
  c.num_active = 458;
  TdShared learner(c, 1);
  std::vector<int32_t> a(458), b(458);
  for (int k = 0; k < 458; ++k) {
    a[k] = k * 13;
    b[k] = k * 13 + 1;
  }
  const std::vector<float> cumulant(P, 1.0f);
  const std::vector<TdTransition> kind{TdTransition::Continue};
  const ParallelConfig parallel{static_cast<int>(state.range(1)), 0};
  for (auto _ : state) {
    learner.update(a, cumulant, b, kind, parallel);
    a.swap(b);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * learner.bytes_per_update()));
}
BENCHMARK(BM_TdSharedModayil)
    ->Args({2160, 1})
    ->Args({2160, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace shoal
