#pragma once
// A fully connected layer over a batch: y = W x + b, with W (out x in) and b (out).

#include <cstdint>
#include <span>
#include <string>

#include "learners/nn/tensor.h"

namespace shoal::nn {

class Linear {
 public:
  // Registers "<name>.w" (out x in) and "<name>.b" (out x 1) in `layout`.
  Linear(ParamLayout& layout, const std::string& name, std::int64_t in, std::int64_t out);

  std::int64_t in() const { return in_; }
  std::int64_t out() const { return out_; }
  const TensorInfo& weight() const { return w_; }
  const TensorInfo& bias() const { return b_; }

  // x (in x B) -> y (out x B); y is resized.
  void forward(const float* params, const ConstRef& x, Matrix& y) const;
  // Accumulates dW += dy x^T and db += row sums of dy into `grads` (same layout as params) and,
  // when dx is not null, writes dx = W^T dy (resized).
  void backward(const float* params, const ConstRef& x, const ConstRef& dy, float* grads,
                Matrix* dx) const;

  // normc weights of norm `std` per output unit, zero bias (the A3C reference's heads).
  void init_normc(std::span<float> params, float std, std::uint64_t seed) const;
  // Glorot-uniform weights, zero bias.
  void init_glorot(std::span<float> params, std::uint64_t seed) const;

 private:
  std::int64_t in_;
  std::int64_t out_;
  TensorInfo w_;
  TensorInfo b_;
  std::uint32_t w_index_;
};

}  // namespace shoal::nn
