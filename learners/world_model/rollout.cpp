#include "learners/world_model/rollout.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/error.h"
#include "learners/world_model/fast_math.h"
#include "learners/world_model/fixed_gemm.h"

namespace shoal::wm {

GruKernel make_gru_kernel(const nn::GruCell& cell, const float* params) {
  GruKernel g;
  const std::int64_t h = cell.hidden(), a = cell.in();
  g.hidden = h;
  g.num_actions = a;
  g.wgh = params + cell.wgh().offset;
  g.wch = params + cell.wch().offset;
  // One-hot inputs select a column of W_gx / W_cx; adding the bias once here is the same
  // arithmetic for every later step.
  g.gate_table.resize(2 * h * a);
  g.cand_table.resize(h * a);
  const float* wgx = params + cell.wgx().offset;
  const float* bg = params + cell.bg().offset;
  const float* wcx = params + cell.wcx().offset;
  const float* bc = params + cell.bc().offset;
  for (std::int64_t c = 0; c < a; ++c) {
    for (std::int64_t i = 0; i < 2 * h; ++i)
      g.gate_table[c * 2 * h + i] = wgx[c * 2 * h + i] + bg[i];
    for (std::int64_t i = 0; i < h; ++i) g.cand_table[c * h + i] = wcx[c * h + i] + bc[i];
  }
  return g;
}

namespace {

// The element-wise half of a step for one column, from its recurrent gate product.
// gates: (2H) W_gh h, turned into [r, u] in place.
inline void gates_to_rh(const GruKernel& g, float* gates, const float* h, std::int32_t a,
                        float* rh) {
  const std::int64_t n = 2 * g.hidden;
  const float* t = g.gate_table.data() + a * n;
  for (std::int64_t i = 0; i < n; ++i) gates[i] = sigmoid_poly(gates[i] + t[i]);
  for (std::int64_t i = 0; i < g.hidden; ++i) rh[i] = gates[i] * h[i];
}

inline void finish(const GruKernel& g, const float* gates, const float* h, std::int32_t a,
                   float* cand, float* h_out) {
  const std::int64_t n = g.hidden;
  const float* t = g.cand_table.data() + a * n;
  const float* u = gates + n;
  for (std::int64_t i = 0; i < n; ++i) {
    const float c = tanh_poly(cand[i] + t[i]);
    cand[i] = c;
    h_out[i] = u[i] * h[i] + (1.0f - u[i]) * c;
  }
}

void grow(std::vector<float>& v, std::int64_t n) {
  if (static_cast<std::int64_t>(v.size()) < n) v.resize(n);
}

}  // namespace

void gru_step(const GruKernel& g, const float* h_in, const std::int32_t* actions, std::int64_t n,
              float* h_out, RolloutScratch& s, const StepRecord* record) {
  const std::int64_t h = g.hidden;
  grow(s.gates, 2 * h * n);
  grow(s.rh, h * n);
  grow(s.cand, h * n);
  fixed_gemm(g.wgh, 2 * h, h, 2 * h, h_in, h, n, s.gates.data(), 2 * h);
  for (std::int64_t j = 0; j < n; ++j)
    gates_to_rh(g, s.gates.data() + j * 2 * h, h_in + j * h, actions[j], s.rh.data() + j * h);
  fixed_gemm(g.wch, h, h, h, s.rh.data(), h, n, s.cand.data(), h);
  for (std::int64_t j = 0; j < n; ++j)
    finish(g, s.gates.data() + j * 2 * h, h_in + j * h, actions[j], s.cand.data() + j * h,
           h_out + j * h);
  if (record) {
    for (std::int64_t j = 0; j < n; ++j) {
      const float* gj = s.gates.data() + j * 2 * h;
      std::memcpy(record->r + j * h, gj, h * sizeof(float));
      std::memcpy(record->u + j * h, gj + h, h * sizeof(float));
    }
    std::memcpy(record->c, s.cand.data(), h * n * sizeof(float));
    std::memcpy(record->rh, s.rh.data(), h * n * sizeof(float));
  }
}

void gru_expand(const GruKernel& g, const float* h_parents, std::int64_t n, float* h_children,
                RolloutScratch& s) {
  const std::int64_t h = g.hidden, na = g.num_actions, m = n * na;
  grow(s.gates, 2 * h * m);
  grow(s.rh, h * m);
  grow(s.cand, h * m);
  // The parents' recurrent gate products go in the last n columns of the gate scratch, then
  // each is copied to its A children (same bits as computing it A times).
  float* parent_gates = s.gates.data() + 2 * h * (m - n);
  fixed_gemm(g.wgh, 2 * h, h, 2 * h, h_parents, h, n, parent_gates, 2 * h);
  for (std::int64_t p = 0; p < n; ++p)
    for (std::int64_t a = na - 1; a >= 0; --a)
      std::memmove(s.gates.data() + (p * na + a) * 2 * h, parent_gates + p * 2 * h,
                   2 * h * sizeof(float));
  for (std::int64_t j = 0; j < m; ++j)
    gates_to_rh(g, s.gates.data() + j * 2 * h, h_parents + (j / na) * h,
                static_cast<std::int32_t>(j % na), s.rh.data() + j * h);
  fixed_gemm(g.wch, h, h, h, s.rh.data(), h, m, s.cand.data(), h);
  for (std::int64_t j = 0; j < m; ++j)
    finish(g, s.gates.data() + j * 2 * h, h_parents + (j / na) * h,
           static_cast<std::int32_t>(j % na), s.cand.data() + j * h, h_children + j * h);
}

void rollout(const GruKernel& g, const float* latents, std::int64_t batch,
             std::span<const std::int32_t> actions, std::int64_t k, float* out,
             const ParallelConfig& parallel) {
  if (static_cast<std::int64_t>(actions.size()) != batch * k)
    throw InvalidArgument("rollout: " + std::to_string(actions.size()) +
                          " actions given, expected batch * k = " + std::to_string(batch * k));
  for (std::size_t i = 0; i < actions.size(); ++i)
    if (actions[i] < 0 || actions[i] >= g.num_actions)
      throw InvalidArgument("rollout: action " + std::to_string(actions[i]) + " at index " +
                            std::to_string(i) + " is out of range [0, " +
                            std::to_string(g.num_actions - 1) + "]");
  const std::int64_t h = g.hidden;
  std::memcpy(out, latents, h * batch * sizeof(float));
  ParallelConfig p = parallel;
  if (p.chunk <= 0) p.chunk = 256;
  parallel_for(batch, p, [&](std::int64_t begin, std::int64_t end) {
    RolloutScratch s;
    const std::int64_t n = end - begin;
    std::vector<std::int32_t> a(n);
    for (std::int64_t j = 0; j < k; ++j) {
      for (std::int64_t b = 0; b < n; ++b) a[b] = actions[(begin + b) * k + j];
      gru_step(g, out + (j * batch + begin) * h, a.data(), n, out + ((j + 1) * batch + begin) * h,
               s);
    }
  });
}

}  // namespace shoal::wm
