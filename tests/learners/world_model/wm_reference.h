#pragma once
// Plain-loop references for the world-model tests, written from the formulas in
// docs/world_model.md and the tensor shapes in learners/nn (column-major, W(i, k) at
// offset + k * rows + i), not from the model's, the kernel's or the planner's code:
//   T: [r, u] = sigmoid(W_gx e_a + W_gh h + b_g), c = tanh(W_cx e_a + W_ch (r * h) + b_c),
//      h' = u * h + (1 - u) * c   (TensorFlow's GRUCell; e_a the one-hot action)
//   G: logit = w_2 . elu(W_1 [h; goal] + b_1) + b_2
// Scalar is float where a test needs exact ties between equal latents, double elsewhere.

#include <cmath>
#include <cstdint>
#include <vector>

#include "learners/nn/tensor.h"
#include "learners/world_model/model.h"

namespace shoal::testing {

inline float weight_at(const float* params, const nn::TensorInfo& t, std::int64_t i,
                       std::int64_t k) {
  return params[t.offset + k * t.rows + i];
}

// One GRU step of T from latent h under action a.
template <class Scalar>
std::vector<Scalar> reference_step(const wm::WorldModel& m, const float* p,
                                   const std::vector<Scalar>& h, std::int32_t a) {
  const auto& g = m.gru();
  const std::int64_t n = g.hidden();
  const auto sigmoid = [](Scalar x) { return Scalar(1) / (Scalar(1) + std::exp(-x)); };
  std::vector<Scalar> r(n), u(n), rh(n), out(n);
  for (std::int64_t i = 0; i < 2 * n; ++i) {
    Scalar s = Scalar(weight_at(p, g.wgx(), i, a)) + Scalar(p[g.bg().offset + i]);
    for (std::int64_t k = 0; k < n; ++k) s += Scalar(weight_at(p, g.wgh(), i, k)) * h[k];
    (i < n ? r[i] : u[i - n]) = sigmoid(s);
  }
  for (std::int64_t k = 0; k < n; ++k) rh[k] = r[k] * h[k];
  for (std::int64_t i = 0; i < n; ++i) {
    Scalar s = Scalar(weight_at(p, g.wcx(), i, a)) + Scalar(p[g.bc().offset + i]);
    for (std::int64_t k = 0; k < n; ++k) s += Scalar(weight_at(p, g.wch(), i, k)) * rh[k];
    const Scalar c = std::tanh(s);
    out[i] = u[i] * h[i] + (Scalar(1) - u[i]) * c;
  }
  return out;
}

// G's logit for latent h against goal latent goal (in double).
template <class Scalar>
double reference_goal_logit(const wm::WorldModel& m, const float* p, const std::vector<Scalar>& h,
                            const std::vector<Scalar>& goal) {
  const auto& w1 = m.goal_fc1().weight();
  const auto& b1 = m.goal_fc1().bias();
  const auto& w2 = m.goal_fc2().weight();
  const std::int64_t lat = static_cast<std::int64_t>(h.size());
  double logit = p[m.goal_fc2().bias().offset];
  for (std::int64_t i = 0; i < w1.rows; ++i) {
    double s = p[b1.offset + i];
    for (std::int64_t k = 0; k < lat; ++k) s += double(weight_at(p, w1, i, k)) * double(h[k]);
    for (std::int64_t k = 0; k < lat; ++k)
      s += double(weight_at(p, w1, i, lat + k)) * double(goal[k]);
    const double elu = s > 0 ? s : std::expm1(s);
    logit += double(weight_at(p, w2, 0, i)) * elu;
  }
  return logit;
}

}  // namespace shoal::testing
