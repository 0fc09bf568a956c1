#pragma once
// Training throughput of A3C (+ ICM) and the fraction of the machine's measured GEMM rate that
// it reaches.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::a3c {

struct GemmRate {
  std::int64_t m = 0, k = 0, n = 0;
  int threads = 0;
  double gflops = 0;  // all threads together (one independent single-threaded GEMM each)
};
// Float GEMM (Eigen, m x k times k x n) on `threads` threads for about `seconds`.
GemmRate measure_gemm(std::int64_t m, std::int64_t k, std::int64_t n, int threads, double seconds);

struct TrainRate {
  std::string name;
  double steps_per_s = 0;     // trained agent steps per second (all workers)
  double flops_per_step = 0;  // network FLOPs per trained agent step (2 per multiply-add)
  double gflops = 0;          // steps_per_s * flops_per_step
  std::int64_t steps = 0;
  double seconds = 0;
};
// Trains a config (A3C JSON) for a warm-up and then `seconds`, and reports the rate.
TrainRate measure_training(const std::string& name, const nlohmann::json& config, double seconds);
// `copies` independent trainers of one config at the same time, each on its own thread(s), as
// the seed-scale sweeps run one-worker runs side by side (one MPI rank per core): the rates and
// steps summed, the longest measurement's seconds.
TrainRate measure_side_by_side(const std::string& name, const nlohmann::json& config, int copies,
                               double seconds);

}  // namespace shoal::a3c
