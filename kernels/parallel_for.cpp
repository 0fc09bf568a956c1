#include "kernels/parallel_for.h"

#include <omp.h>

namespace shoal {

int max_threads() { return omp_get_max_threads(); }

namespace detail {

void run_chunks(std::int64_t num_chunks, int threads, void (*task)(void*, std::int64_t),
                void* context) {
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t c = 0; c < num_chunks; ++c) task(context, c);
}

}  // namespace detail
}  // namespace shoal
