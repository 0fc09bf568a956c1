#pragma once
// The one threading facade of shoal: static chunks of an index range over OpenMP.
// Env and learner code never touches OpenMP directly.

#include <algorithm>
#include <cstdint>

namespace shoal {

// How a range is split. `threads` <= 1 runs serially on the caller. `chunk` is the number of
// items per task; 0 means one equal chunk per thread. Chunks are assigned statically, so a
// given (n, threads, chunk) always maps the same items to the same thread.
struct ParallelConfig {
  int threads = 1;
  std::int64_t chunk = 0;
};

// Number of hardware threads OpenMP would use by default.
int max_threads();

namespace detail {
// Runs task(c) for c in [0, num_chunks) on `threads` OpenMP threads, static schedule.
void run_chunks(std::int64_t num_chunks, int threads, void (*task)(void*, std::int64_t),
                void* context);
}  // namespace detail

// Calls body(begin, end) over disjoint chunks covering [0, n). body must not throw: an
// exception cannot cross an OpenMP region.
template <class Body>
void parallel_for(std::int64_t n, const ParallelConfig& config, Body&& body) {
  if (n <= 0) return;
  const int threads = std::max(1, config.threads);
  std::int64_t chunk = config.chunk > 0 ? config.chunk : (n + threads - 1) / threads;
  chunk = std::max<std::int64_t>(1, chunk);
  const std::int64_t num_chunks = (n + chunk - 1) / chunk;
  if (threads == 1 || num_chunks == 1) {
    for (std::int64_t c = 0; c < num_chunks; ++c) body(c * chunk, std::min(n, (c + 1) * chunk));
    return;
  }
  struct Context {
    Body* body;
    std::int64_t n, chunk;
  } context{&body, n, chunk};
  detail::run_chunks(
      num_chunks, threads,
      [](void* p, std::int64_t c) {
        auto* ctx = static_cast<Context*>(p);
        (*ctx->body)(c * ctx->chunk, std::min(ctx->n, (c + 1) * ctx->chunk));
      },
      &context);
}

}  // namespace shoal
