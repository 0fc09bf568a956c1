// `shoal bench`: env throughput with a random policy, one copy-bandwidth figure per thread count.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "apps/commands.h"
#include "batch_envs/registry.h"
#include "bench/busy_load.h"
#include "bench/throughput.h"
#include "core/error.h"

namespace shoal::cli {
namespace {

struct BenchArgs {
  std::vector<std::string> envs;
  std::vector<int64_t> num_envs{16384, 65536};
  std::vector<int> threads{1, 2};
  double seconds = 0.5;
  int repetitions = 5;
  int load = 0;
  bool fixed_threads = false;
  bool json = false;
  std::vector<std::string> configs;  // one row per config, in the same run ("" = defaults)
};

void run_bench(BenchArgs args) {
  if (args.envs.empty()) args.envs = registered_envs();
  // The competitors start before any thread of ours and stop when the bench returns.
  const BusyLoad load(args.load);
  std::map<int, double> membw;
  for (int t : args.threads) membw[t] = measure_copy_bandwidth_gbs(t);
  if (args.configs.empty()) args.configs.push_back("");
  const bool several = args.configs.size() > 1;
  if (!args.json)
    std::printf("%-16s %9s %7s %14s %10s %10s %9s %8s%s\n", "env", "num_envs", "threads", "steps/s",
                "bytes/step", "membw GB/s", "bw frac", "on >1 t", several ? "  config" : "");
  for (const auto& env : args.envs) {
    for (int64_t n : args.num_envs) {
      for (int t : args.threads) {
        for (const auto& config : args.configs) {
          BenchOptions options;
          options.env = env;
          options.num_envs = n;
          options.threads = t;
          options.adaptive = !args.fixed_threads;
          options.seconds = args.seconds;
          options.repetitions = args.repetitions;
          if (!config.empty()) options.config = parse_json_option("--config", config);
          auto r = bench_env(options, membw[t]);
          r.load = args.load;
          if (args.json) {
            nlohmann::json j = r.to_json();
            if (!config.empty()) j["config"] = options.config;
            std::cout << j.dump() << std::endl;
          } else {
            std::printf("%-16s %9lld %7d %14.4g %10.1f %10.1f %9.3f %8.2f%s%s\n", env.c_str(),
                        static_cast<long long>(n), t, r.steps_per_s, r.bytes_per_step, r.membw_gbs,
                        r.bw_fraction, r.several_share, several ? "  " : "",
                        several ? config.c_str() : "");
            std::fflush(stdout);
          }
        }
      }
    }
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Env throughput with a random policy (steps/s)");
  cmd->add_option("--env", args->envs, "Env id(s); default: every registered env");
  cmd->add_option("--num-envs", args->num_envs, "Batch size(s)")->capture_default_str();
  cmd->add_option("--threads", args->threads, "Thread count(s)")->capture_default_str();
  cmd->add_option("--seconds", args->seconds, "Seconds per repetition")->capture_default_str();
  cmd->add_option("--repetitions", args->repetitions, "Repetitions (the median is reported)")
      ->capture_default_str();
  cmd->add_option("--load", args->load,
                  "Busy competitor processes to run during the bench (started and stopped by it)")
      ->capture_default_str();
  cmd->add_flag("--fixed-threads", args->fixed_threads,
                "Step on exactly --threads threads (default: one thread while that is faster)");
  cmd->add_flag("--json", args->json, "One JSON object per line instead of a table");
  cmd->add_option("--config", args->configs,
                  "Env config overrides as a JSON object, e.g. '{\"obs\": \"pixels\"}'; "
                  "repeat for one row each in the same run");
  cmd->callback([args] { run_bench(*args); });
}

nlohmann::json parse_json_option(const std::string& option, const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidArgument(option + " '" + text + "' is not valid JSON: " + e.what());
  }
}

void add_envs_command(CLI::App& app) {
  app.add_subcommand("envs", "List the registered env ids")->callback([] {
    for (const auto& id : registered_envs()) std::cout << id << "\n";
  });
}

}  // namespace shoal::cli
