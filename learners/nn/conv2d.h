#pragma once
// A 2-D convolution with TensorFlow's SAME padding, as an im2col gather followed by one GEMM over
// the whole batch.
//
// A sample's image is one column in HWC order (channel fastest). The weight is (out_channels x
// kernel*kernel*in_channels) with the patch in (ky, kx, c) order, so one kernel tap copies
// in_channels contiguous floats. The im2col matrix holds one patch per output pixel of every
// sample: (kernel*kernel*in_channels) x (out_h*out_w*B); the GEMM W * cols then writes the
// output pixels of all samples, channel fastest, which is the HWC column layout again.

#include <cstdint>
#include <span>
#include <string>

#include "learners/nn/linear.h"
#include "learners/nn/tensor.h"

namespace shoal::nn {

struct ImageShape {
  std::int64_t height = 0;
  std::int64_t width = 0;
  std::int64_t channels = 0;
  std::int64_t size() const { return height * width * channels; }
  bool operator==(const ImageShape&) const = default;
};

class Conv2d {
 public:
  // Registers "<name>.w" and "<name>.b". SAME padding: out = ceil(in / stride), the padding
  // total max((out - 1) * stride + kernel - in, 0) split with the smaller half before.
  Conv2d(ParamLayout& layout, const std::string& name, ImageShape in, std::int64_t out_channels,
         std::int64_t kernel, std::int64_t stride);

  ImageShape in_shape() const { return in_; }
  ImageShape out_shape() const { return out_; }
  const TensorInfo& weight() const { return w_; }
  const TensorInfo& bias() const { return b_; }
  std::int64_t kernel() const { return kernel_; }
  std::int64_t stride() const { return stride_; }
  // SAME padding before the first row and column (the rest of the total pads after the last).
  std::int64_t pad_top() const { return pad_top_; }
  std::int64_t pad_left() const { return pad_left_; }

  // The im2col matrix of x (in.size() x B): (kernel*kernel*in_channels) x (out_h*out_w*B),
  // resized. InvalidArgument when x has the wrong number of rows.
  void im2col(const ConstRef& x, Matrix& cols) const;
  // x (in.size() x B) -> y (out.size() x B), resized. `cols` receives the im2col matrix; keep it
  // (or rebuild it with im2col) for backward.
  void forward(const float* params, const ConstRef& x, Matrix& y, Matrix& cols) const;
  // From forward's `cols`, accumulates dW and db into `grads`; when dx is not null writes the
  // input gradient (resized). `dcols` is scratch.
  void backward(const float* params, const Matrix& cols, const ConstRef& dy, float* grads,
                Matrix* dx, Matrix& dcols) const;

  // Glorot-uniform weights (fan_in = k*k*cin, fan_out = k*k*cout, as TF's conv layers), zero bias.
  void init_glorot(std::span<float> params, std::uint64_t seed) const;

 private:
  // The kernel-row taps of output column ox: input columns ix0 + kx, inside the image for kx in
  // [lo, hi) (empty when hi <= lo).
  struct Taps {
    std::int64_t ix0, lo, hi;
  };
  Taps row_taps(std::int64_t ox) const;

  ImageShape in_;
  ImageShape out_;
  std::int64_t kernel_;
  std::int64_t stride_;
  std::int64_t pad_top_;
  std::int64_t pad_left_;
  TensorInfo w_;
  TensorInfo b_;
  std::uint32_t w_index_;
};

// Converts a batch of CHW images (the env's frame-stack layout) to HWC columns.
void chw_to_hwc(const float* chw, ImageShape shape, std::int64_t batch, Matrix& hwc);

}  // namespace shoal::nn
