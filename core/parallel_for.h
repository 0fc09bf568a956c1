#pragma once
// The data-parallel facade of shoal: static chunks of an index range over OpenMP. Env and
// learner code never touches OpenMP directly.
//
// Which concurrency lives where, and why:
// - Loops of equal, independent items (envs of a batch, agents, predictions, samples of a
//   training batch, k-means restarts) go through parallel_for here. The static chunks map the
//   same items to the same chunk for any thread count, which is what makes their results
//   bit-identical for 1 and 2 threads.
// - Long-lived tasks that are not a loop use std::thread where they start, because each runs
//   its own loop for the whole call and a pool of chunks would not fit:
//   the A3C trainer's asynchronous workers (learners/a3c/trainer.cpp; Hogwild-style, results
//   depend on the interleaving by design); the GEMM-rate probes (learners/nn/gemm_peak.cpp,
//   learners/a3c/bench.cpp), one timed product loop per thread; and the MPI sweep's rank 0
//   (sweep/sweep_mpi.cpp), whose writer thread and local-run thread overlap file output and its
//   own runs with the MPI message loop.
// - Python's AsyncVectorEnv (python/shoal/vector.py) keeps one background ThreadPoolExecutor
//   worker that steps its groups with the GIL released, so that the caller's Python work
//   overlaps the stepping; each group's step is itself a parallel_for inside the module.

#include <algorithm>
#include <cstdint>
#include <type_traits>

namespace shoal {

// How a range is split. `threads` <= 1 runs serially on the caller. `chunk` is the number of
// items per task; 0 means one equal chunk per thread. Chunks are assigned statically, so a
// given (n, threads, chunk) always maps the same items to the same thread.
// `adaptive`: a repeated call (BatchEnv::step) may run on one thread while that measures
// faster, as when another process holds a core (core/adaptive_threads.h); parallel_for
// itself always uses `threads`.
struct ParallelConfig {
  int threads = 1;
  std::int64_t chunk = 0;
  bool adaptive = true;
};

// Number of hardware threads OpenMP would use by default.
int max_threads();

namespace detail {
// Runs task(c) for c in [0, num_chunks) on `threads` OpenMP threads, static schedule.
void run_chunks(std::int64_t num_chunks, int threads, void (*task)(void*, std::int64_t),
                void* context);
bool run_checked_chunks(std::int64_t num_chunks, int threads, bool (*check)(void*, std::int64_t),
                        void (*task)(void*, std::int64_t), void* context);

struct ChunkPlan {
  std::int64_t n, chunk, num_chunks;
  int threads;
  std::int64_t begin(std::int64_t c) const { return c * chunk; }
  std::int64_t end(std::int64_t c) const { return std::min(n, (c + 1) * chunk); }
};

inline ChunkPlan plan_chunks(std::int64_t n, const ParallelConfig& config) {
  const int threads = std::max(1, config.threads);
  std::int64_t chunk = config.chunk > 0 ? config.chunk : (n + threads - 1) / threads;
  chunk = std::max<std::int64_t>(1, chunk);
  return {n, chunk, (n + chunk - 1) / chunk, threads};
}
}  // namespace detail

// Calls body(begin, end) over disjoint chunks covering [0, n). body must not throw: an
// exception cannot cross an OpenMP region.
template <class Body>
void parallel_for(std::int64_t n, const ParallelConfig& config, Body&& body) {
  if (n <= 0) return;
  const auto plan = detail::plan_chunks(n, config);
  if (plan.threads == 1 || plan.num_chunks == 1) {
    for (std::int64_t c = 0; c < plan.num_chunks; ++c) body(plan.begin(c), plan.end(c));
    return;
  }
  struct Context {
    std::remove_reference_t<Body>* body;
    detail::ChunkPlan plan;
  } context{&body, plan};
  detail::run_chunks(
      plan.num_chunks, plan.threads,
      [](void* p, std::int64_t c) {
        auto* ctx = static_cast<Context*>(p);
        (*ctx->body)(ctx->plan.begin(c), ctx->plan.end(c));
      },
      &context);
}

// Two passes over the same chunks in one parallel region: check(begin, end) -> bool on every
// chunk, then, only if every check passed, body(begin, end). Each chunk meets the same thread
// in both passes, so what the check read is still in that core's cache. Returns whether body
// ran. This is how a call is validated in parallel without stepping anything when it is bad.
template <class Check, class Body>
bool parallel_check_then_for(std::int64_t n, const ParallelConfig& config, Check&& check,
                             Body&& body) {
  if (n <= 0) return true;
  const auto plan = detail::plan_chunks(n, config);
  if (plan.threads == 1 || plan.num_chunks == 1) {
    bool ok = true;
    for (std::int64_t c = 0; c < plan.num_chunks; ++c) ok &= check(plan.begin(c), plan.end(c));
    if (!ok) return false;
    for (std::int64_t c = 0; c < plan.num_chunks; ++c) body(plan.begin(c), plan.end(c));
    return true;
  }
  struct Context {
    std::remove_reference_t<Check>* check;
    std::remove_reference_t<Body>* body;
    detail::ChunkPlan plan;
  } context{&check, &body, plan};
  return detail::run_checked_chunks(
      plan.num_chunks, plan.threads,
      [](void* p, std::int64_t c) {
        auto* ctx = static_cast<Context*>(p);
        return static_cast<bool>((*ctx->check)(ctx->plan.begin(c), ctx->plan.end(c)));
      },
      [](void* p, std::int64_t c) {
        auto* ctx = static_cast<Context*>(p);
        (*ctx->body)(ctx->plan.begin(c), ctx->plan.end(c));
      },
      &context);
}

}  // namespace shoal
