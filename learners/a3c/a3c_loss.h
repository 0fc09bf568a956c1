#pragma once
// The A3C loss pieces: n-step returns over a batched rollout and the per-step policy/value/
// entropy terms with their gradients at the network heads.

#include <cstdint>
#include <span>

#include "learners/a3c/a3c_config.h"
#include "learners/nn/tensor.h"

namespace shoal::a3c {

// Returns of a rollout of T steps for B envs, arrays indexed t * B + b. R_{T} = bootstrap[b]
// (V of the observation after the rollout) and R_t = r_t + gamma * (1 - done_t) * R_{t+1}: an
// episode end inside the rollout cuts the sum there (no bootstrap past a terminal step).
void n_step_returns(std::span<const float> rewards, std::span<const std::uint8_t> dones,
                    std::span<const float> bootstrap, std::int64_t steps, std::int64_t envs,
                    float gamma, std::span<float> returns);

// Sums of the terms over the samples seen so far (each already divided by the total count).
struct A3cLossParts {
  double policy = 0;   // -mean log pi(a) * advantage
  double value = 0;    // mean 1/2 (V - R)^2
  double entropy = 0;  // mean entropy of pi
  double total(double value_coef, double entropy_coef) const {
    return policy + value_coef * value - entropy_coef * entropy;
  }
};

// One step's share of  L = policy + value_coef * value - entropy_coef * entropy  where every
// mean is over `count` samples in all (the whole rollout). log_probs (A x B), value (1 x B),
// actions and returns (B). Adds to `parts`, and writes dlogits (A x B) and dvalue (1 x B): the
// gradient of L at the logits (through the log-softmax) and at the value head. The advantage
// R - V is a constant (no gradient reaches V through the policy term).
void a3c_step_loss(const nn::Matrix& log_probs, const nn::Matrix& value,
                   std::span<const std::int32_t> actions, std::span<const float> returns,
                   std::int64_t count, float value_coef, float entropy_coef, A3cLossParts& parts,
                   nn::Matrix& dlogits, nn::Matrix& dvalue, nn::Matrix& scratch);

// Global norms of a gradient before clipping: the policy part's (the whole gradient's with joint
// clipping) and the ICM part's (0 with joint clipping).
struct GradNorms {
  float policy = 0, icm = 0;
};

// Multiplies the gradient by `scale` (the loss scale), then clips it to global norm `max_norm`:
// with Clip::Separate the policy part [0, policy_size) and the ICM part (the rest) each on its
// own, as the reference does; with Clip::Joint as one vector.
GradNorms scale_and_clip(std::span<float> grads, std::size_t policy_size, float scale,
                         float max_norm, Clip mode);

}  // namespace shoal::a3c
