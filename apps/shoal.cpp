// The `shoal` command line: parses arguments, calls library code, prints results.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <map>

#include "batch_envs/registry.h"
#include "bench/throughput.h"
#include "kernels/error.h"

namespace {

// `shoal bench`: every requested (env, num_envs, threads), one bandwidth figure per thread count.
int run_bench(std::vector<std::string> envs, const std::vector<int64_t>& num_envs,
              const std::vector<int>& threads, double seconds, int repetitions, bool json) {
  if (envs.empty()) envs = shoal::registered_envs();
  std::map<int, double> membw;
  for (int t : threads) membw[t] = shoal::measure_copy_bandwidth_gbs(t);
  if (!json)
    std::printf("%-16s %9s %7s %14s %10s %10s %9s\n", "env", "num_envs", "threads",
                "steps/s", "bytes/step", "membw GB/s", "bw frac");
  for (const auto& env : envs) {
    std::map<int64_t, double> one_thread;
    for (int64_t n : num_envs) {
      for (int t : threads) {
        shoal::BenchOptions options;
        options.env = env;
        options.num_envs = n;
        options.threads = t;
        options.seconds = seconds;
        options.repetitions = repetitions;
        const auto r = shoal::bench_env(options, membw[t]);
        if (json) {
          std::cout << r.to_json().dump() << std::endl;
        } else {
          std::printf("%-16s %9lld %7d %14.4g %10.1f %10.1f %9.3f\n", env.c_str(),
                      static_cast<long long>(n), t, r.steps_per_s, r.bytes_per_step, r.membw_gbs,
                      r.bw_fraction);
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shoal: batched RL environments and learners on the CPU"};
  app.require_subcommand(1);

  // bench
  auto* bench = app.add_subcommand("bench", "Env throughput with a random policy (steps/s)");
  std::vector<std::string> envs;
  std::vector<int64_t> num_envs{16384, 65536};
  std::vector<int> threads{1, 2};
  double seconds = 0.5;
  int repetitions = 5;
  bool json = false;
  bench->add_option("--env", envs, "Env id(s); default: every registered env");
  bench->add_option("--num-envs", num_envs, "Batch size(s)")->capture_default_str();
  bench->add_option("--threads", threads, "Thread count(s)")->capture_default_str();
  bench->add_option("--seconds", seconds, "Seconds per repetition")->capture_default_str();
  bench->add_option("--repetitions", repetitions, "Repetitions (median reported)")
      ->capture_default_str();
  bench->add_flag("--json", json, "One JSON object per line instead of a table");

  // envs
  auto* list = app.add_subcommand("envs", "List the registered env ids");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*bench) return run_bench(envs, num_envs, threads, seconds, repetitions, json);
    if (*list) {
      for (const auto& id : shoal::registered_envs()) std::cout << id << "\n";
      return 0;
    }
  } catch (const shoal::Error& e) {
    std::cerr << "shoal: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
