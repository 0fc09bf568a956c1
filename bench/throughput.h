#pragma once
// The throughput harness behind `shoal bench`: env steps per second with a random policy
// writing the actions each step, next to a copy bandwidth measured in the same run.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal {

// The benchmark's policy: a uniform random action for env i at step `tick`, as a hash of the two.
// Branch-free 32-bit arithmetic, so a loop over envs vectorises and costs well under a
// nanosecond per action, leaving the env step dominant. tests/python reproduces it in numpy.
inline int32_t bench_action(int64_t i, uint32_t tick, uint32_t num_actions) {
  uint32_t x = static_cast<uint32_t>(i) * 0x9E3779B9u ^ tick * 0x85EBCA6Bu;
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return static_cast<int32_t>(((x >> 16) * num_actions) >> 16);
}

struct BenchOptions {
  std::string env;
  int64_t num_envs = 16384;
  int threads = 1;
  double seconds = 0.5;  // per repetition
  int repetitions = 5;   // the median is reported
  nlohmann::json config = nlohmann::json::object();
};

struct BenchResult {
  std::string env;
  int64_t num_envs = 0;
  int threads = 0;
  double steps_per_s = 0;     // median over repetitions, env-steps (all envs) per second
  double bytes_per_step = 0;  // batch memory one env step touches (from the env spec)
  double membw_gbs = 0;       // copy bandwidth with the same threads, measured just before
  double bw_fraction = 0;     // steps_per_s * bytes_per_step / membw

  nlohmann::json to_json() const;
};

// Median copy bandwidth in GB/s (bytes read + bytes written) over a buffer far larger than
// the caches.
double measure_copy_bandwidth_gbs(int threads, std::size_t bytes = std::size_t{256} << 20,
                                  int repetitions = 5);

// One bandwidth figure may be shared by several env runs with the same thread count.
BenchResult bench_env(const BenchOptions& options, double membw_gbs);

}  // namespace shoal
