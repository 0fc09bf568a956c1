#pragma once
// An LSTM cell over a batch (the A3C reference's BasicLSTMCell): gates [i, f, g, o] =
// W_x x + W_h h_prev + b, c = sigmoid(f) * c_prev + sigmoid(i) * tanh(g), h = sigmoid(o) * tanh(c).
// The forget-gate bias starts at 1 (init), which is what TensorFlow's forget_bias = 1 adds.

#include <cstdint>
#include <span>
#include <string>

#include "learners/nn/gate_block.h"
#include "learners/nn/tensor.h"

namespace shoal::nn {

// What one forward step keeps for its backward step. Shapes: x (in x B), h_prev/c_prev/c/h
// (H x B), gates (4H x B) after their nonlinearities, tanh_c (H x B).
struct LstmStep {
  Matrix x, h_prev, c_prev, gates, c, tanh_c, h;
};

class LstmCell {
 public:
  // Registers "<name>.wx" (4H x in), "<name>.wh" (4H x H), "<name>.b" (4H x 1).
  LstmCell(ParamLayout& layout, const std::string& name, std::int64_t in, std::int64_t hidden);

  std::int64_t in() const { return in_; }
  std::int64_t hidden() const { return hidden_; }

  // One step for the whole batch; fills every field of `step` (step.h, step.c are the outputs).
  void forward(const float* params, const ConstRef& x, const ConstRef& h_prev,
               const ConstRef& c_prev, LstmStep& step) const;
  // Back through one step: dh, dc are the gradients reaching step.h and step.c. Accumulates the
  // parameter gradients into `grads`; writes dx (when not null), dh_prev and dc_prev (resized).
  void backward(const float* params, const LstmStep& step, const ConstRef& dh, const ConstRef& dc,
                float* grads, Matrix* dx, Matrix& dh_prev, Matrix& dc_prev) const;

  // Glorot-uniform weights, zero bias except forget gate = 1.
  void init(std::span<float> params, std::uint64_t seed) const;

 private:
  std::int64_t in_, hidden_;
  GateBlock w_;  // [i, f, g, o] gates (4H rows)
};

}  // namespace shoal::nn
