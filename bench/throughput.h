#pragma once
// The throughput harness behind `shoal bench`: env steps per second with a random policy
// writing the actions each step, next to a copy bandwidth measured in the same run.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/hash_policy.h"  // bench_action, the policy the runs use

namespace shoal {

struct BenchOptions {
  std::string env;
  int64_t num_envs = 16384;
  int threads = 1;
  bool adaptive = true;  // step() may drop to one thread when that is faster
  double seconds = 0.5;  // per repetition
  int repetitions = 5;   // the median is reported
  nlohmann::json config = nlohmann::json::object();
};

struct BenchResult {
  std::string env;
  int64_t num_envs = 0;
  int threads = 0;
  bool adaptive = true;
  int load = 0;               // competing busy processes during the run
  double several_share = 0;   // share of the timed steps that ran on more than one thread
  double steps_per_s = 0;     // median over repetitions, env-steps (all envs) per second
  double bytes_per_step = 0;  // batch memory one env step touches (from the env spec)
  double membw_gbs = 0;       // copy bandwidth with the same threads, measured just before
  double bw_fraction = 0;     // steps_per_s * bytes_per_step / membw
  // The engine's column storage for the whole batch (every AlignedBuffer the env allocated:
  // state, observations, outputs), counted as it was made.
  double engine_bytes_per_env = 0;

  nlohmann::json to_json() const;
};

// Median copy bandwidth in GB/s (bytes read + bytes written) over a buffer far larger than
// the caches.
double measure_copy_bandwidth_gbs(int threads, std::size_t bytes = std::size_t{256} << 20,
                                  int repetitions = 5);

// One bandwidth figure may be shared by several env runs with the same thread count.
BenchResult bench_env(const BenchOptions& options, double membw_gbs);

}  // namespace shoal
