#pragma once
// The machine's float GEMM throughput as this build's Eigen reaches it, and the float FMA units'
// own peak, measured in the same process as a benchmark so that "fraction of GEMM peak" and
// "fraction of FMA peak" compare like with like on a noisy host.

#include <cstdint>

namespace shoal::nn {

// GFLOP/s (2 m n k per product) of `threads` threads each multiplying its own (m x k) by (k x n)
// float matrices for about `seconds`; the median over 3 rounds.
double measure_gemm_gflops(std::int64_t m, std::int64_t n, std::int64_t k, int threads,
                           double seconds = 0.3);

// GFLOP/s (2 per multiply-add) of `threads` threads each running independent chains of float
// fused multiply-adds on the widest vectors this build targets, with no loads or stores: the
// ceiling any float kernel of the build can reach; the median over 3 rounds.
double measure_fma_peak_gflops(int threads, double seconds = 0.3);

}  // namespace shoal::nn
