#include "learners/nn/conv2d.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "learners/nn/init.h"

namespace shoal::nn {
namespace {

std::int64_t same_out(std::int64_t in, std::int64_t stride) { return (in + stride - 1) / stride; }

std::int64_t same_pad_before(std::int64_t in, std::int64_t out, std::int64_t kernel,
                             std::int64_t stride) {
  return std::max<std::int64_t>((out - 1) * stride + kernel - in, 0) / 2;
}

// A few floats are copied inline; a long run by memcpy.
inline void copy_floats(float* dst, const float* src, std::int64_t n) {
  if (n >= 16) {
    std::memcpy(dst, src, sizeof(float) * static_cast<std::size_t>(n));
    return;
  }
  for (std::int64_t i = 0; i < n; ++i) dst[i] = src[i];
}

}  // namespace

Conv2d::Conv2d(ParamLayout& layout, const std::string& name, ImageShape in,
               std::int64_t out_channels, std::int64_t kernel, std::int64_t stride)
    : in_(in), kernel_(kernel), stride_(stride) {
  if (in.height <= 0 || in.width <= 0 || in.channels <= 0 || out_channels <= 0 || kernel <= 0 ||
      stride <= 0) {
    throw InvalidArgument("conv '" + name + "': input " + std::to_string(in.height) + "x" +
                          std::to_string(in.width) + "x" + std::to_string(in.channels) +
                          ", out_channels " + std::to_string(out_channels) + ", kernel " +
                          std::to_string(kernel) + ", stride " + std::to_string(stride) +
                          ": every size must be positive");
  }
  out_ = {same_out(in.height, stride), same_out(in.width, stride), out_channels};
  pad_top_ = same_pad_before(in.height, out_.height, kernel, stride);
  pad_left_ = same_pad_before(in.width, out_.width, kernel, stride);
  w_index_ = static_cast<std::uint32_t>(
      layout.add(name + ".w", out_channels, kernel * kernel * in.channels));
  w_ = layout.tensor(w_index_);
  b_ = layout.tensor(layout.add(name + ".b", out_channels, 1));
}

void Conv2d::im2col(const ConstRef& x, Matrix& cols) const {
  if (x.rows() != in_.size()) {
    throw InvalidArgument("conv input has " + std::to_string(x.rows()) + " rows, expected " +
                          std::to_string(in_.size()) + " (" + std::to_string(in_.height) + "x" +
                          std::to_string(in_.width) + "x" + std::to_string(in_.channels) + ")");
  }
  const std::int64_t batch = x.cols();
  const std::int64_t pixels = out_.height * out_.width;
  const std::int64_t c = in_.channels;
  const std::int64_t patch = kernel_ * kernel_ * c;
  cols.resize(patch, pixels * batch);

  // One patch column per output pixel of every sample; taps outside the image are zero. In HWC
  // the taps of one kernel row are kernel * channels consecutive floats of the input (kx steps
  // one pixel whatever the stride), so each row is one copy, cut where it leaves the image.
  for (std::int64_t b = 0; b < batch; ++b) {
    const float* image = x.col(b).data();
    for (std::int64_t oy = 0; oy < out_.height; ++oy) {
      for (std::int64_t ox = 0; ox < out_.width; ++ox) {
        float* dst = cols.col(b * pixels + oy * out_.width + ox).data();
        const Taps t = row_taps(ox);
        for (std::int64_t ky = 0; ky < kernel_; ++ky) {
          const std::int64_t iy = oy * stride_ - pad_top_ + ky;
          float* row = dst + ky * kernel_ * c;
          if (iy < 0 || iy >= in_.height || t.hi <= t.lo) {
            std::fill(row, row + kernel_ * c, 0.0f);
            continue;
          }
          std::fill(row, row + t.lo * c, 0.0f);
          copy_floats(row + t.lo * c, image + (iy * in_.width + t.ix0 + t.lo) * c,
                      (t.hi - t.lo) * c);
          std::fill(row + t.hi * c, row + kernel_ * c, 0.0f);
        }
      }
    }
  }
}

Conv2d::Taps Conv2d::row_taps(std::int64_t ox) const {
  const std::int64_t ix0 = ox * stride_ - pad_left_;
  return {ix0, std::max<std::int64_t>(0, -ix0), std::min(kernel_, in_.width - ix0)};
}

void Conv2d::forward(const float* params, const ConstRef& x, Matrix& y, Matrix& cols) const {
  im2col(x, cols);
  const std::int64_t batch = x.cols();
  const std::int64_t pixels = out_.height * out_.width;

  // One GEMM for the batch; its (out_channels x pixels*batch) result is the HWC output columns.
  y.resize(out_.size(), batch);
  MatrixMap out(y.data(), out_.channels, pixels * batch);
  out.noalias() = view(params, w_) * cols;
  out.colwise() += view(params, b_).col(0);
}

void Conv2d::backward(const float* params, const Matrix& cols, const ConstRef& dy, float* grads,
                      Matrix* dx, Matrix& dcols) const {
  const std::int64_t batch = dy.cols();
  const std::int64_t pixels = out_.height * out_.width;
  const std::int64_t c = in_.channels;
  if (dy.rows() != out_.size() || cols.cols() != pixels * batch) {
    throw InvalidArgument(
        "conv backward: dy is " + std::to_string(dy.rows()) + " x " + std::to_string(dy.cols()) +
        " with an im2col of " + std::to_string(cols.cols()) + " columns, expected " +
        std::to_string(out_.size()) + " rows and " + std::to_string(pixels * batch) + " columns");
  }
  // The gradient as (out_channels x pixels*batch); a strided dy is made contiguous first.
  Matrix dy_copy;
  const float* dy_data = dy.data();
  if (dy.outerStride() != dy.rows()) {
    dy_copy = dy;
    dy_data = dy_copy.data();
  }
  ConstMatrixMap g(dy_data, out_.channels, pixels * batch);
  // dW as the transpose of cols * g^T: so the im2col matrix is GEMM's left operand, which Eigen
  // packs from contiguous runs of each column. As the right operand of g * cols^T it was
  // gathered 4 floats per column at a time, and that packing took 14% of a conv+ICM run.
  const Matrix dw_t = cols * g.transpose();
  view(grads, w_) += dw_t.transpose();
  view(grads, b_).col(0) += g.rowwise().sum();
  if (dx == nullptr) return;

  // col2im: every patch entry adds its gradient back to the input pixel it was copied from.
  dcols.resize(cols.rows(), cols.cols());
  dcols.noalias() = view(params, w_).transpose() * g;
  dx->setZero(in_.size(), batch);
  for (std::int64_t b = 0; b < batch; ++b) {
    float* image = dx->col(b).data();
    for (std::int64_t oy = 0; oy < out_.height; ++oy) {
      for (std::int64_t ox = 0; ox < out_.width; ++ox) {
        const float* src = dcols.col(b * pixels + oy * out_.width + ox).data();
        // A kernel row's inside taps at once (as in im2col): each input float receives its
        // additions in the same order as tap by tap, so the sums are the same bits.
        const Taps t = row_taps(ox);
        if (t.hi <= t.lo) continue;
        for (std::int64_t ky = 0; ky < kernel_; ++ky) {
          const std::int64_t iy = oy * stride_ - pad_top_ + ky;
          if (iy < 0 || iy >= in_.height) continue;
          const float* taps = src + (ky * kernel_ + t.lo) * c;
          float* pixels_out = image + (iy * in_.width + t.ix0 + t.lo) * c;
          const std::int64_t n = (t.hi - t.lo) * c;
          for (std::int64_t k = 0; k < n; ++k) pixels_out[k] += taps[k];
        }
      }
    }
  }
}

void Conv2d::init_glorot(std::span<float> params, std::uint64_t seed) const {
  const std::int64_t area = kernel_ * kernel_;
  init_glorot_uniform(params, w_, area * in_.channels, area * out_.channels, seed, w_index_);
  init_zeros(params, b_);
}

void chw_to_hwc(const float* chw, ImageShape shape, std::int64_t batch, Matrix& hwc) {
  const std::int64_t plane = shape.height * shape.width;
  hwc.resize(shape.size(), batch);
  for (std::int64_t b = 0; b < batch; ++b) {
    const float* src = chw + b * shape.size();
    float* dst = hwc.col(b).data();
    for (std::int64_t p = 0; p < plane; ++p) {
      for (std::int64_t ch = 0; ch < shape.channels; ++ch) {
        dst[p * shape.channels + ch] = src[ch * plane + p];
      }
    }
  }
}

}  // namespace shoal::nn
