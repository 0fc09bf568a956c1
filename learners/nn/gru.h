#pragma once
// A GRU cell over a batch, TensorFlow's GRUCell form:
//   [r, u] = sigmoid(W_gx x + W_gh h_prev + b_g),  c = tanh(W_cx x + W_ch (r * h_prev) + b_c),
//   h = u * h_prev + (1 - u) * c.
// The gate bias starts at 1, as TensorFlow's does.

#include <cstdint>
#include <span>
#include <string>

#include "learners/nn/gate_block.h"
#include "learners/nn/tensor.h"

namespace shoal::nn {

// What one forward step keeps for backward. x (in x B); h_prev, r, u, c, rh (= r * h_prev), h
// (H x B).
struct GruStep {
  Matrix x, h_prev, r, u, c, rh, h;
};

class GruCell {
 public:
  // Registers "<name>.wgx" (2H x in), "<name>.wgh" (2H x H), "<name>.bg" (2H x 1),
  // "<name>.wcx" (H x in), "<name>.wch" (H x H), "<name>.bc" (H x 1).
  GruCell(ParamLayout& layout, const std::string& name, std::int64_t in, std::int64_t hidden);

  std::int64_t in() const { return in_; }
  std::int64_t hidden() const { return hidden_; }
  const TensorInfo& wgx() const { return gates_.wx; }
  const TensorInfo& wgh() const { return gates_.wh; }
  const TensorInfo& bg() const { return gates_.b; }
  const TensorInfo& wcx() const { return cand_.wx; }
  const TensorInfo& wch() const { return cand_.wh; }
  const TensorInfo& bc() const { return cand_.b; }

  // One step for the whole batch; fills `step` (step.h is the output).
  void forward(const float* params, const ConstRef& x, const ConstRef& h_prev, GruStep& step) const;
  // Back through one step from dh (gradient reaching step.h). Accumulates parameter gradients;
  // writes dx (when not null) and dh_prev (resized).
  void backward(const float* params, const GruStep& step, const ConstRef& dh, float* grads,
                Matrix* dx, Matrix& dh_prev) const;

  // Glorot-uniform weights, gate bias 1, candidate bias 0.
  void init(std::span<float> params, std::uint64_t seed) const;

 private:
  std::int64_t in_, hidden_;
  GateBlock gates_;  // reset and update gates (2H rows)
  GateBlock cand_;   // candidate state (H rows)
};

}  // namespace shoal::nn
