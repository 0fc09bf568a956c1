#pragma once
// The machine's float GEMM throughput as this build's Eigen reaches it, measured in the same
// process as a benchmark so that "fraction of GEMM peak" compares like with like on a noisy host.

#include <cstdint>

namespace shoal::nn {

// GFLOP/s (2 m n k per product) of `threads` threads each multiplying its own (m x k) by (k x n)
// float matrices for about `seconds`; the median over 3 rounds.
double measure_gemm_gflops(std::int64_t m, std::int64_t n, std::int64_t k, int threads,
                           double seconds = 0.3);

}  // namespace shoal::nn
