#include "bench/throughput.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <vector>

#include "batch_envs/registry.h"
#include "core/aligned_buffer.h"
#include "core/parallel_for.h"

namespace shoal {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void random_actions(int32_t* out, int64_t begin, int64_t end, uint32_t tick, uint32_t n) {
  for (int64_t i = begin; i < end; ++i) out[i] = bench_action(i, tick, n);
}

}  // namespace

nlohmann::json BenchResult::to_json() const {
  return {{"env", env},
          {"num_envs", num_envs},
          {"threads", threads},
          {"adaptive", adaptive},
          {"load", load},
          {"several_share", several_share},
          {"steps_per_s", steps_per_s},
          {"bytes_per_step", bytes_per_step},
          {"membw_gbs", membw_gbs},
          {"bw_fraction", bw_fraction},
          {"engine_bytes_per_env", engine_bytes_per_env}};
}

double measure_copy_bandwidth_gbs(int threads, std::size_t bytes, int repetitions) {
  const std::size_t n = bytes / sizeof(double);
  AlignedBuffer<double> src(n), dst(n);
  const ParallelConfig config{threads, 0};
  auto copy = [&] {
    parallel_for(static_cast<int64_t>(n), config, [&](int64_t b, int64_t e) {
      std::memcpy(dst.data() + b, src.data() + b, (e - b) * sizeof(double));
    });
  };
  // First touch from the same threads that copy later, then timed copies.
  parallel_for(static_cast<int64_t>(n), config, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) src[i] = dst[i] = 1.0;
  });
  copy();
  std::vector<double> gbs;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = Clock::now();
    copy();
    gbs.push_back(2.0 * static_cast<double>(n * sizeof(double)) / seconds_since(t0) / 1e9);
  }
  return median(gbs);
}

BenchResult bench_env(const BenchOptions& options, double membw_gbs) {
  MakeOptions make;
  make.num_envs = options.num_envs;
  make.config = options.config;
  make.parallel = {options.threads, 0, options.adaptive};
  std::size_t engine_bytes = 0;
  std::unique_ptr<BatchEnv> env;
  {
    const CountAlignedBytes count(engine_bytes);
    env = make_env(options.env, make);
  }
  env->reset(uint64_t{12345});
  const auto n = static_cast<uint32_t>(env->spec().num_actions);
  AlignedBuffer<int32_t> actions(options.num_envs);
  uint32_t tick = 0;

  // One iteration = the policy writes a batch of actions, then the batch steps. The policy
  // runs on as many threads as the env's steps do now (one while one is faster), as a policy
  // that writes its actions in the env's own chunks would.
  auto iterate = [&] {
    ++tick;
    ParallelConfig policy = make.parallel;
    policy.threads = env->step_threads().preferred_threads();
    parallel_for(options.num_envs, policy,
                 [&](int64_t b, int64_t e) { random_actions(actions.data(), b, e, tick, n); });
    env->step(actions.span());
  };

  // Warm up, then size a repetition to about options.seconds.
  int64_t iters = 1;
  for (;;) {
    const auto t0 = Clock::now();
    for (int64_t k = 0; k < iters; ++k) iterate();
    const double dt = seconds_since(t0);
    if (dt > 0.05) {
      iters = std::max<int64_t>(1, static_cast<int64_t>(iters * options.seconds / dt));
      break;
    }
    iters *= 2;
  }
  std::vector<double> rates;
  const int64_t calls0 = env->step_threads().calls();
  const int64_t several0 = env->step_threads().calls_on_several_threads();
  for (int r = 0; r < options.repetitions; ++r) {
    const auto t0 = Clock::now();
    for (int64_t k = 0; k < iters; ++k) iterate();
    rates.push_back(static_cast<double>(iters * options.num_envs) / seconds_since(t0));
  }

  BenchResult result;
  result.env = options.env;
  result.num_envs = options.num_envs;
  result.threads = options.threads;
  result.adaptive = options.adaptive;
  result.several_share =
      static_cast<double>(env->step_threads().calls_on_several_threads() - several0) /
      static_cast<double>(std::max<int64_t>(1, env->step_threads().calls() - calls0));
  result.steps_per_s = median(rates);
  result.bytes_per_step = env->spec().bytes_per_step;
  result.membw_gbs = membw_gbs;
  result.bw_fraction = result.steps_per_s * result.bytes_per_step / (membw_gbs * 1e9);
  result.engine_bytes_per_env =
      static_cast<double>(engine_bytes) / static_cast<double>(options.num_envs);
  return result;
}

}  // namespace shoal
