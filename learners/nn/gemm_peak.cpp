#include "learners/nn/gemm_peak.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "learners/nn/tensor.h"

namespace shoal::nn {

double measure_gemm_gflops(std::int64_t m, std::int64_t n, std::int64_t k, int threads,
                           double seconds) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> rounds;
  for (int round = 0; round < 3; ++round) {
    std::atomic<std::int64_t> products{0};
    // Every thread runs until the deadline; products finished by then are counted.
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::duration<double>(seconds);
    auto work = [&] {
      const Matrix a = Matrix::Constant(m, k, 0.5f), b = Matrix::Constant(k, n, 0.25f);
      Matrix c(m, n);
      std::int64_t done = 0;
      while (Clock::now() < deadline) {
        c.noalias() = a * b;
        ++done;
      }
      products += done;
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    rounds.push_back(2.0 * m * n * k * static_cast<double>(products.load()) / elapsed * 1e-9);
  }
  std::sort(rounds.begin(), rounds.end());
  return rounds[1];
}

}  // namespace shoal::nn
