#include "core/parallel_for.h"

#include <omp.h>

#include <cstdlib>

namespace shoal {

int max_threads() { return omp_get_max_threads(); }

namespace {
// How long an idle OpenMP worker spins before it sleeps. libomp's default is 200 ms: a worker
// keeps a core busy for that long after every parallel call, which takes half a core from
// whatever else runs between the calls (a learner beside the envs, a one-thread step chosen by
// core/adaptive_threads.h while another process holds the other core). One millisecond
// still spans the gap between back-to-back batch steps, so those do not pay for a wake-up.
// Set here, before the runtime reads it at its first parallel region; a value the user set in
// the environment wins.
const bool kBlocktimeSet = [] { return setenv("KMP_BLOCKTIME", "1", /*overwrite=*/0) == 0; }();
}  // namespace

namespace detail {

void run_chunks(std::int64_t num_chunks, int threads, void (*task)(void*, std::int64_t),
                void* context) {
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t c = 0; c < num_chunks; ++c) task(context, c);
}

bool run_checked_chunks(std::int64_t num_chunks, int threads, bool (*check)(void*, std::int64_t),
                        void (*task)(void*, std::int64_t), void* context) {
  // One explicit barrier between the passes and none inside them: on two cores of this kind of
  // machine each synchronisation costs microseconds, as much as stepping thousands of envs.
  // Chunks are dealt in contiguous blocks per thread, identically in both passes.
  bool ok = true;
#pragma omp parallel num_threads(threads)
  {
    const std::int64_t t = omp_get_thread_num(), team = omp_get_num_threads();
    const std::int64_t first = num_chunks * t / team, last = num_chunks * (t + 1) / team;
    bool mine = true;
    for (std::int64_t c = first; c < last; ++c) mine &= check(context, c);
    if (!mine) {
#pragma omp atomic write
      ok = false;
    }
#pragma omp barrier
    bool all_ok;
#pragma omp atomic read
    all_ok = ok;
    if (all_ok)
      for (std::int64_t c = first; c < last; ++c) task(context, c);
  }
  return ok;
}

}  // namespace detail
}  // namespace shoal
