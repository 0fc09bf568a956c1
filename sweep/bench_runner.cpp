#include "sweep/bench_runner.h"

#include "batch_envs/config.h"
#include "bench/throughput.h"
#include "core/error.h"

namespace shoal::sweep {
namespace {

constexpr const char* kKind = "bench";

// A run's parameters, checked: the bench's options and the bandwidth buffer's size.
struct BenchParams {
  BenchOptions options;
  std::size_t membw_bytes = 0;
};

BenchParams bench_params(const nlohmann::json& p) {
  BenchParams b;
  BenchOptions& o = b.options;
  o.env = config_string(kKind, p, "env");
  o.config = p.at("config");
  if (!o.config.is_object())
    throw ConfigError(std::string(kKind) + ": 'config' = " + o.config.dump() +
                      " must be an object of env config keys");
  o.num_envs = config_int(kKind, p, "num_envs", 1, int64_t{1} << 30);
  o.threads = static_cast<int>(config_int(kKind, p, "threads", 1, 1024));
  o.adaptive = p.at("adaptive").get<bool>();
  o.seconds = config_positive(kKind, p, "seconds");
  o.repetitions = static_cast<int>(config_int(kKind, p, "repetitions", 1, 1000));
  b.membw_bytes = static_cast<std::size_t>(config_int(kKind, p, "membw_mib", 1, 1 << 16)) << 20;
  return b;
}

RunOutput run_bench(const nlohmann::json& p, uint64_t /*seed*/, const RunContext& /*ctx*/) {
  const BenchParams b = bench_params(p);
  const BenchResult r =
      bench_env(b.options, measure_copy_bandwidth_gbs(b.options.threads, b.membw_bytes));
  RunOutput out;
  out.deterministic = false;
  out.metrics = {
      {"steps_per_s", r.steps_per_s},       {"membw_gbs", r.membw_gbs},
      {"bytes_per_step", r.bytes_per_step}, {"bw_fraction", r.bw_fraction},
      {"several_share", r.several_share},   {"engine_bytes_per_env", r.engine_bytes_per_env}};
  return out;
}

}  // namespace

RunnerKind bench_runner() {
  RunnerKind k;
  k.description = "the steps/s of one batch with a random policy, beside the copy bandwidth";
  k.defaults = {{"env", "FishMaze-v0"}, {"config", nlohmann::json::object()},
                {"num_envs", 16384},    {"threads", 1},
                {"adaptive", false},    {"seconds", 0.5},
                {"repetitions", 5},     {"membw_mib", 256}};
  k.run = run_bench;
  k.validate = [](const nlohmann::json& p) { bench_params(p); };
  k.deterministic = false;
  return k;
}

}  // namespace shoal::sweep
