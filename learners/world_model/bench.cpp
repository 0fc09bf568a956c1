#include "learners/world_model/bench.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

#include "core/parallel_for.h"
#include "core/rng.h"
#include "learners/nn/gemm_peak.h"
#include "learners/world_model/model.h"
#include "learners/world_model/planner.h"
#include "learners/world_model/rollout.h"

namespace shoal::wm {
namespace {

// Median rate (work units per second) of `work` units done by `body`, repeated.
double median_rate(double seconds, int repetitions, double work,
                   const std::function<void()>& body) {
  std::vector<double> rates;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    std::int64_t calls = 0;
    double el = 0;
    do {
      body();
      ++calls;
      el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < seconds);
    rates.push_back(work * calls / el);
  }
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

}  // namespace

KernelBench bench_kernels(int threads, std::int64_t batch, std::int64_t steps, std::int64_t games,
                          double seconds, int repetitions) {
  KernelBench r;
  r.threads = threads;
  // The GEMM yardstick on as many threads as the kernels below. Eigen's own threading is off
  // (EIGEN_DONT_PARALLELIZE), so each thread multiplies its own matrices.
  r.gemm_gflops = nn::measure_gemm_gflops(1024, 1024, 1024, threads, seconds);
  r.fma_gflops = nn::measure_fma_peak_gflops(threads, seconds);
  const WorldModel model(ModelShape{});
  ParamVector params(model.num_params());
  model.init(params, 7);
  const std::int64_t h = model.shape().latent, na = model.shape().num_actions;
  const ParallelConfig par{threads, 0};
  // Rollout: `batch` latents x `steps` random actions.
  {
    std::vector<float> z(h * batch), out(h * batch * (steps + 1));
    std::vector<std::int32_t> acts(batch * steps);
    CounterRng rng(3, 0, 0, RngStream::Bench);
    for (auto& v : z) v = rng.uniform_float() * 2 - 1;
    for (auto& a : acts)
      a = static_cast<std::int32_t>(rng.uniform_int(static_cast<std::uint32_t>(na)));
    const GruKernel k = make_gru_kernel(model.gru(), params.data());
    r.transitions_per_s =
        median_rate(seconds, repetitions, static_cast<double>(batch * steps),
                    [&] { rollout(k, z.data(), batch, acts, steps, out.data(), par); });
    r.rollout_gflops = r.transitions_per_s * 2.0 * (2 * h * h + h * h) / 1e9;
  }
  // Planning: `games` games, depth 5.
  {
    std::vector<float> z(h * games), zg(h * games);
    CounterRng rng(4, 0, 0, RngStream::Bench);
    for (auto& v : z) v = rng.uniform_float() * 2 - 1;
    for (auto& v : zg) v = rng.uniform_float() * 2 - 1;
    const BfsPlanner planner(model, params.data(), 5);
    r.plans_per_s = median_rate(seconds, repetitions, static_cast<double>(games),
                                [&] { planner.plan(z.data(), zg.data(), games, par); });
    // Per plan: W_gh on every parent (the root and all inner nodes), W_ch and G's first layer
    // on every node, G's output layer on every node.
    const double m = static_cast<double>(model.goal_fc1().weight().rows);
    double inner = 1, level = 1;
    for (int d = 1; d < 5; ++d) inner += (level *= static_cast<double>(na));
    const double nodes = static_cast<double>(planner.nodes());
    const double flops = 2.0 * (inner * 2 * h * h + nodes * (h * h + m * h + m));
    r.plan_gflops = r.plans_per_s * flops / 1e9;
  }
  // Encoder: images per second in chunks of 64.
  {
    const std::int64_t n = 512;
    std::vector<std::uint8_t> pix(n * 784);
    CounterRng rng(5, 0, 0, RngStream::Bench);
    for (auto& p : pix) p = static_cast<std::uint8_t>(rng.uniform_int(256));
    std::vector<const std::uint8_t*> rows(n);
    for (std::int64_t i = 0; i < n; ++i) rows[i] = pix.data() + i * 784;
    std::vector<float> z(h * n);
    r.encodes_per_s = median_rate(seconds, repetitions, static_cast<double>(n), [&] {
      model.encode_parallel(params.data(), rows.data(), n, z.data(), par);
    });
    const auto flops = model.encoder_flops();
    r.encode_gflops = r.encodes_per_s * flops.forward / 1e9;
    // Forward + backward in chunks of 64 images, as training does (one cache and one gradient
    // array per chunk).
    constexpr std::int64_t kChunk = 64;
    const std::int64_t chunks = n / kChunk;
    std::vector<EncoderCache> caches(chunks);
    std::vector<ParamVector> grads(chunks, ParamVector(model.num_params()));
    nn::Matrix dz(h, kChunk);
    for (std::int64_t k = 0; k < dz.size(); ++k) dz.data()[k] = rng.uniform_float() - 0.5f;
    r.encoder_train_per_s = median_rate(seconds, repetitions, static_cast<double>(n), [&] {
      parallel_for(chunks, {threads, 1}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t c = begin; c < end; ++c) {
          model.encode(params.data(), rows.data() + c * kChunk, kChunk, nullptr, caches[c]);
          model.encoder_backward(params.data(), caches[c], dz, grads[c].data());
        }
      });
    });
    r.encoder_train_gflops = r.encoder_train_per_s * (flops.forward + flops.backward) / 1e9;
  }
  return r;
}

}  // namespace shoal::wm
