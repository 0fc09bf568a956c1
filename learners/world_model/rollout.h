#pragma once
// The batched latent rollout kernel: B latents advanced through the GRU transition T, each by its
// own action, as matrix products over the whole batch (docs/world_model.md, "batched rollouts").
//
// The GRU input is a one-hot action, so W_gx x and W_cx x are columns of those matrices: they are
// folded with the biases into per-action tables once, and a step costs the two recurrent products
// (W_gh h and W_ch (r * h)) over the batch plus element-wise work. The products are fixed_gemm,
// whose per-column results do not depend on the batch, so a batched rollout equals single-sample
// rollouts bit for bit, for any chunking or thread count. The math is nn::GruCell's (TensorFlow's
// GRUCell); results agree with GruCell::forward to float rounding (different summation order and
// exp_poly instead of libm).

#include <cstdint>
#include <span>
#include <vector>

#include "core/parallel_for.h"
#include "learners/nn/gru.h"

namespace shoal::wm {

// Raw views of a GruCell's recurrent weights plus the per-action tables, built from a parameter
// array. Valid while that array lives and is unchanged.
struct GruKernel {
  std::int64_t hidden = 0, num_actions = 0;
  const float* wgh = nullptr;     // (2H x H)
  const float* wch = nullptr;     // (H x H)
  std::vector<float> gate_table;  // (2H x A): wgx(:, a) + bg
  std::vector<float> cand_table;  // (H x A): wcx(:, a) + bc
};
GruKernel make_gru_kernel(const nn::GruCell& cell, const float* params);

// Per-call scratch of the kernel (grown on demand, never shrunk).
struct RolloutScratch {
  std::vector<float> gates, rh, cand;
};

// Optional record of a step's intermediates, for GruCell::backward: r, u, c, rh (H x n each).
struct StepRecord {
  float* r = nullptr;
  float* u = nullptr;
  float* c = nullptr;
  float* rh = nullptr;
};

// One step for n columns: h_out(:, j) = T(h_in(:, j), actions[j]). h_in and h_out are (H x n),
// leading dimension H, and may not alias. Precondition: 0 <= actions[j] < num_actions.
void gru_step(const GruKernel& g, const float* h_in, const std::int32_t* actions, std::int64_t n,
              float* h_out, RolloutScratch& scratch, const StepRecord* record = nullptr);

// Every action from every parent: child p * A + a = T(h_parent(:, p), a). h_children is
// (H x n * A). W_gh h is computed once per parent and shared by its A children; the result is
// bitwise gru_step's.
void gru_expand(const GruKernel& g, const float* h_parents, std::int64_t n, float* h_children,
                RolloutScratch& scratch);

// k steps for B latents: latents (H x B), actions (B x k, row-major: actions[b * k + j]);
// out (H x B x (k + 1)): block j holds the latents after j steps (block 0 a copy of the input).
// Parallel over fixed column chunks; results do not depend on `parallel`.
void rollout(const GruKernel& g, const float* latents, std::int64_t batch,
             std::span<const std::int32_t> actions, std::int64_t k, float* out,
             const ParallelConfig& parallel);

}  // namespace shoal::wm
