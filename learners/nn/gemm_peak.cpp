#include "learners/nn/gemm_peak.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "learners/nn/tensor.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace shoal::nn {
namespace {

// GFLOP/s of `threads` threads at once for about `seconds`, the median of 3 rounds. Each thread
// of each round makes its own work with make_work() (its own matrices); a call of the work
// returns the floating-point operations it did.
template <class MakeWork>
double median_gflops(int threads, double seconds, const MakeWork& make_work) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> rounds;
  for (int round = 0; round < 3; ++round) {
    std::atomic<double> flops{0};
    // Every thread runs until the deadline; work finished by then is counted.
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::duration<double>(seconds);
    auto body = [&] {
      auto work = make_work();
      double done = 0;
      while (Clock::now() < deadline) done += work();
      flops += done;
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(body);
    body();
    for (std::thread& t : pool) t.join();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    rounds.push_back(flops.load() / elapsed * 1e-9);
  }
  std::sort(rounds.begin(), rounds.end());
  return rounds[1];
}

// One register-wide float vector, its fused multiply-add, and a barrier that keeps a value in a
// register as it is (in memory for the plain one), so the compiler cannot hoist or fold the
// chains: 16 lanes where the build targets AVX-512, 8 with AVX2 + FMA, else a 4-lane multiply
// and add (no fused instruction).
#if defined(__AVX512F__)
using FloatVector = __m512;
constexpr int kLanes = 16;
FloatVector fmadd(FloatVector a, FloatVector b, FloatVector c) { return _mm512_fmadd_ps(a, b, c); }
FloatVector splat(float x) { return _mm512_set1_ps(x); }
void hold(FloatVector& v) { asm volatile("" : "+v"(v)); }
#elif defined(__AVX2__) && defined(__FMA__)
using FloatVector = __m256;
constexpr int kLanes = 8;
FloatVector fmadd(FloatVector a, FloatVector b, FloatVector c) { return _mm256_fmadd_ps(a, b, c); }
FloatVector splat(float x) { return _mm256_set1_ps(x); }
void hold(FloatVector& v) { asm volatile("" : "+x"(v)); }
#else
using FloatVector = float __attribute__((vector_size(16)));
constexpr int kLanes = 4;
FloatVector fmadd(FloatVector a, FloatVector b, FloatVector c) { return a * b + c; }
FloatVector splat(float x) { return FloatVector{x, x, x, x}; }
void hold(FloatVector& v) { asm volatile("" : "+m"(v)); }
#endif

// Ten independent accumulators: enough chains in flight to cover the FMA latency (4 cycles) on
// two FMA pipes, and few enough to stay in registers with AVX2's 16.
constexpr int kChains = 10;
constexpr std::int64_t kFmaRounds = 1 << 16;

double fma_chains() {
  FloatVector acc[kChains];
  FloatVector a = splat(0.9999f);
  const FloatVector b = splat(1e-6f);
  for (int i = 0; i < kChains; ++i) acc[i] = splat(0.001f * static_cast<float>(i));
  for (std::int64_t r = 0; r < kFmaRounds; ++r) {
#pragma GCC unroll 10
    for (int i = 0; i < kChains; ++i) acc[i] = fmadd(acc[i], a, b);
    hold(a);
  }
  for (int i = 1; i < kChains; ++i) acc[0] = fmadd(acc[i], a, acc[0]);
  hold(acc[0]);
  return 2.0 * kChains * kLanes * static_cast<double>(kFmaRounds);
}

}  // namespace

double measure_fma_peak_gflops(int threads, double seconds) {
  return median_gflops(threads, seconds, [] { return fma_chains; });
}

double measure_gemm_gflops(std::int64_t m, std::int64_t n, std::int64_t k, int threads,
                           double seconds) {
  return median_gflops(threads, seconds, [m, n, k] {
    return [a = Matrix::Constant(m, k, 0.5f).eval(), b = Matrix::Constant(k, n, 0.25f).eval(),
            c = Matrix(m, n),
            flops = 2.0 * static_cast<double>(m * n) * static_cast<double>(k)]() mutable {
      c.noalias() = a * b;
      return flops;
    };
  });
}

}  // namespace shoal::nn
