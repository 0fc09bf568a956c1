#include "learners/a3c/bench.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "learners/a3c/trainer.h"
#include "learners/nn/tensor.h"

namespace shoal::a3c {

GemmRate measure_gemm(std::int64_t m, std::int64_t k, std::int64_t n, int threads, double seconds) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> rates(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      nn::Matrix a = nn::Matrix::Random(m, k), b = nn::Matrix::Random(k, n), c(m, n);
      c.noalias() = a * b;  // warm-up
      const auto start = Clock::now();
      std::int64_t reps = 0;
      double dt = 0;
      do {
        c.noalias() = a * b;
        ++reps;
        dt = std::chrono::duration<double>(Clock::now() - start).count();
      } while (dt < seconds);
      rates[t] = 2.0 * m * k * n * reps / dt / 1e9 + 0 * c(0, 0);
    });
  for (auto& p : pool) p.join();
  GemmRate g{m, k, n, threads, 0};
  for (double r : rates) g.gflops += r;
  return g;
}

TrainRate measure_training(const std::string& name, const nlohmann::json& config, double seconds) {
  using Clock = std::chrono::steady_clock;
  nlohmann::json c = config;
  c["log_interval_s"] = 1e6;  // no snapshots while measuring
  Trainer t(parse_a3c_config(c));
  const std::int64_t batch = t.config().workers * t.config().envs_per_worker * t.config().rollout;
  // Warm-up (buffers sized and their pages touched: first touch of the conv network's
  // activations costs page faults), then one calibration round that sets the budget.
  t.train(2 * batch);
  const std::int64_t c0 = t.progress().steps;
  const auto w0 = Clock::now();
  t.train(c0 + batch);
  const double warm = std::chrono::duration<double>(Clock::now() - w0).count();
  TrainRate r;
  r.name = name;
  const std::int64_t s0 = t.progress().steps;
  const double estimate = static_cast<double>(s0 - c0) / std::max(warm, 1e-6);
  const auto start = Clock::now();
  t.train(s0 + std::max<std::int64_t>(batch, static_cast<std::int64_t>(estimate * seconds)));
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.steps = t.progress().steps - s0;
  r.steps_per_s = static_cast<double>(r.steps) / r.seconds;
  r.flops_per_step = 2.0 * t.model().macs_per_trained_step();
  r.gflops = r.steps_per_s * r.flops_per_step / 1e9;
  return r;
}

TrainRate measure_side_by_side(const std::string& name, const nlohmann::json& config, int copies,
                               double seconds) {
  std::vector<TrainRate> rates(static_cast<std::size_t>(copies));
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < rates.size(); ++k)
    pool.emplace_back([&, k] { rates[k] = measure_training(name, config, seconds); });
  for (auto& p : pool) p.join();
  TrainRate sum = rates[0];
  sum.steps_per_s = sum.gflops = 0;
  sum.steps = 0;
  for (const auto& r : rates) {
    sum.steps_per_s += r.steps_per_s;
    sum.gflops += r.gflops;
    sum.steps += r.steps;
    sum.seconds = std::max(sum.seconds, r.seconds);
  }
  return sum;
}

}  // namespace shoal::a3c
