#pragma once
// Throughput of the world model's kernels (docs/world_model.md): latent transitions/s of the
// rollout kernel, depth-5 BFS plans/s, the encoder forward and forward + backward, and an Eigen
// float GEMM timed in the same run as the machine's achievable peak, so each kernel's GFLOP/s
// can be given as a fraction of it; also the FMA units' own peak (no memory traffic), the
// ceiling no float kernel passes.

#include <cstdint>

namespace shoal::wm {

struct KernelBench {
  int threads = 1;
  double gemm_gflops = 0;        // Eigen 1024^3 float GEMM on `threads` threads
  double fma_gflops = 0;         // independent fused multiply-adds in registers, `threads` threads
  double transitions_per_s = 0;  // rollout kernel, latent steps
  double rollout_gflops = 0;
  double plans_per_s = 0;  // depth-5 BFS plans
  double plan_gflops = 0;
  double encodes_per_s = 0;  // encoder images/s (planning needs two per game)
  double encode_gflops = 0;
  double encoder_train_per_s = 0;  // encoder forward + backward, images/s (training)
  double encoder_train_gflops = 0;
};

// Medians over `repetitions` runs of about `seconds` each. Random model parameters (the kernels'
// cost does not depend on their values).
KernelBench bench_kernels(int threads, std::int64_t rollout_batch, std::int64_t rollout_steps,
                          std::int64_t plan_games, double seconds, int repetitions);

}  // namespace shoal::wm
