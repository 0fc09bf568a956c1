// The direct convolution kernels: forward and the weight gradient bit for bit against scalar
// loops of the same recipe; all three outputs against Conv2d's im2col + GEMM path and the input
// gradient against finite differences; a column's result does not depend on its batch; one
// scratch serves layers of other shapes; shapes the kernels cannot take are errors.
#include "learners/nn/conv_direct.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "learners/nn/grad_check.h"
#include "tests/learners/nn/nn_test_util.h"

namespace shoal::nn {
namespace {

using testing::random_matrix;
using testing::random_params;
using testing::weighted_sum;

struct Shape {
  std::int64_t h, w, c, co, k, s;
};

// The A3C encoder's four layers, the world model's 5x5 layers, stride 1, channel counts of one
// to three vectors and images smaller than the kernel.
const std::array kShapes = {
    Shape{42, 42, 4, 32, 3, 2}, Shape{21, 21, 32, 32, 3, 2}, Shape{11, 11, 32, 32, 3, 2},
    Shape{6, 6, 32, 32, 3, 2},  Shape{28, 28, 1, 32, 5, 2},  Shape{14, 14, 32, 32, 5, 2},
    Shape{7, 6, 8, 16, 3, 1},   Shape{5, 9, 16, 24, 3, 2},   Shape{2, 3, 24, 8, 5, 3},
};

std::string name(const Shape& s) {
  return std::to_string(s.h) + "x" + std::to_string(s.w) + "x" + std::to_string(s.c) + " -> " +
         std::to_string(s.co) + " k" + std::to_string(s.k) + " s" + std::to_string(s.s);
}

// The input value that tap (ky, kx) of output pixel (oy, ox) reads, zero outside the image.
float tap(const Conv2d& conv, const float* image, std::int64_t oy, std::int64_t ox, std::int64_t ky,
          std::int64_t kx, std::int64_t ci) {
  const ImageShape in = conv.in_shape();
  const std::int64_t iy = oy * conv.stride() - conv.pad_top() + ky;
  const std::int64_t ix = ox * conv.stride() - conv.pad_left() + kx;
  if (iy < 0 || iy >= in.height || ix < 0 || ix >= in.width) return 0.0f;
  return image[(iy * in.width + ix) * in.channels + ci];
}

// Forward's recipe: from the bias, fma of every tap in (ky, kx, c) order, outside taps included.
Matrix forward_recipe(const Conv2d& conv, const std::vector<float>& p, const Matrix& x) {
  const ImageShape in = conv.in_shape(), out = conv.out_shape();
  const std::int64_t k = conv.kernel();
  Matrix y(out.size(), x.cols());
  for (std::int64_t b = 0; b < x.cols(); ++b)
    for (std::int64_t oy = 0; oy < out.height; ++oy)
      for (std::int64_t ox = 0; ox < out.width; ++ox)
        for (std::int64_t o = 0; o < out.channels; ++o) {
          float acc = p[conv.bias().offset + o];
          for (std::int64_t ky = 0; ky < k; ++ky)
            for (std::int64_t kx = 0; kx < k; ++kx)
              for (std::int64_t ci = 0; ci < in.channels; ++ci) {
                const std::int64_t col = (ky * k + kx) * in.channels + ci;
                acc = std::fma(p[conv.weight().offset + col * out.channels + o],
                               tap(conv, x.col(b).data(), oy, ox, ky, kx, ci), acc);
              }
          y((oy * out.width + ox) * out.channels + o, b) = acc;
        }
  return y;
}

// The weight gradient's recipe: per sample, an fma sum from zero over the pixels in row-major
// order, added into the gradient (the bias the same with plain additions).
void weight_grad_recipe(const Conv2d& conv, const Matrix& x, const Matrix& dy,
                        std::vector<float>& g) {
  const ImageShape in = conv.in_shape(), out = conv.out_shape();
  const std::int64_t k = conv.kernel(), patch = k * k * in.channels;
  for (std::int64_t b = 0; b < x.cols(); ++b) {
    for (std::int64_t col = 0; col < patch; ++col) {
      const std::int64_t ky = col / (k * in.channels), kx = col / in.channels % k,
                         ci = col % in.channels;
      for (std::int64_t o = 0; o < out.channels; ++o) {
        float acc = 0.0f;
        for (std::int64_t oy = 0; oy < out.height; ++oy)
          for (std::int64_t ox = 0; ox < out.width; ++ox)
            acc = std::fma(dy((oy * out.width + ox) * out.channels + o, b),
                           tap(conv, x.col(b).data(), oy, ox, ky, kx, ci), acc);
        g[conv.weight().offset + col * out.channels + o] += acc;
      }
    }
    for (std::int64_t o = 0; o < out.channels; ++o) {
      float acc = 0.0f;
      for (std::int64_t px = 0; px < out.height * out.width; ++px)
        acc += dy(px * out.channels + o, b);
      g[conv.bias().offset + o] += acc;
    }
  }
}

float max_abs_diff(const float* a, const float* b, std::size_t n) {
  float m = 0;
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(ConvDirect, ForwardIsItsScalarRecipeBitForBitAndMatchesIm2col) {
  for (const Shape& s : kShapes) {
    ParamLayout layout;
    Conv2d conv(layout, "c", {s.h, s.w, s.c}, s.co, s.k, s.s);
    const std::vector<float> p = random_params(layout.size(), 21);
    const Matrix x = random_matrix(conv.in_shape().size(), 3, 22);
    ConvScratch scratch;
    Matrix y;
    conv_forward_direct(conv, p.data(), x, y, scratch);
    const Matrix recipe = forward_recipe(conv, p, x);
    ASSERT_EQ(y.rows(), recipe.rows()) << name(s);
    ASSERT_EQ(y.cols(), recipe.cols()) << name(s);
    EXPECT_EQ(std::memcmp(y.data(), recipe.data(), sizeof(float) * y.size()), 0) << name(s);
    Matrix ref, cols;
    conv.forward(p.data(), x, ref, cols);
    EXPECT_LT((y - ref).cwiseAbs().maxCoeff(), 1e-4f) << name(s);
  }
}

TEST(ConvDirect, BackwardMatchesItsRecipeAndIm2col) {
  for (const Shape& s : kShapes) {
    ParamLayout layout;
    Conv2d conv(layout, "c", {s.h, s.w, s.c}, s.co, s.k, s.s);
    const std::vector<float> p = random_params(layout.size(), 31);
    const Matrix x = random_matrix(conv.in_shape().size(), 3, 32);
    const Matrix dy = random_matrix(conv.out_shape().size(), 3, 33);
    const bool with_dx = direct_conv_fits(conv, true);
    // Gradients accumulate: start every array from the same non-zero values.
    const std::vector<float> start = random_params(layout.size(), 34);
    std::vector<float> g = start, recipe = start, ref = start;
    ConvScratch scratch;
    Matrix dx, ref_dx, cols, dcols;
    conv_backward_direct(conv, p.data(), x, dy, g.data(), with_dx ? &dx : nullptr, scratch);
    weight_grad_recipe(conv, x, dy, recipe);
    EXPECT_EQ(std::memcmp(g.data(), recipe.data(), sizeof(float) * g.size()), 0) << name(s);
    conv.im2col(x, cols);
    conv.backward(p.data(), cols, dy, ref.data(), &ref_dx, dcols);
    EXPECT_LT(max_abs_diff(g.data(), ref.data(), g.size()), 2e-3f) << name(s);
    if (with_dx) {
      ASSERT_EQ(dx.rows(), ref_dx.rows()) << name(s);
      EXPECT_LT((dx - ref_dx).cwiseAbs().maxCoeff(), 1e-4f) << name(s);
    }
  }
}

TEST(ConvDirect, InputAndWeightGradientsMatchFiniteDifferences) {
  ParamLayout layout;
  Conv2d conv(layout, "c", {5, 4, 8}, 16, 3, 2);
  std::vector<float> p = random_params(layout.size(), 41);
  Matrix x = random_matrix(conv.in_shape().size(), 2, 42);
  const Matrix r = random_matrix(conv.out_shape().size(), 2, 43);
  ConvScratch scratch;
  std::vector<float> g(p.size(), 0.0f);
  Matrix dx;
  conv_backward_direct(conv, p.data(), x, r, g.data(), &dx, scratch);
  auto loss = [&] {
    Matrix y;
    ConvScratch s;
    conv_forward_direct(conv, p.data(), x, y, s);
    return weighted_sum(y, r);
  };
  const auto wcheck = check_gradients(p, g, loss, 2000, 1e-2f);
  EXPECT_LT(wcheck.max_error, 1e-2);
  EXPECT_EQ(wcheck.max_numeric_at_zero, 0.0);
  const auto xcheck =
      check_gradients({x.data(), static_cast<std::size_t>(x.size())},
                      {dx.data(), static_cast<std::size_t>(dx.size())}, loss, 2000, 1e-2f);
  EXPECT_LT(xcheck.max_error, 1e-2);
  EXPECT_EQ(xcheck.max_numeric_at_zero, 0.0);
}

TEST(ConvDirect, AColumnDoesNotDependOnItsBatchOrOnTheScratchsLastLayer) {
  ParamLayout layout;
  Conv2d big(layout, "a", {11, 11, 32}, 32, 3, 2);
  Conv2d small(layout, "b", {6, 6, 32}, 32, 3, 2);
  const std::vector<float> p = random_params(layout.size(), 51);
  const Matrix x = random_matrix(big.in_shape().size(), 4, 52);
  const Matrix dy = random_matrix(big.out_shape().size(), 4, 53);
  ConvScratch shared;
  Matrix all, dx_all;
  conv_forward_direct(big, p.data(), x, all, shared);
  std::vector<float> g_all(p.size(), 0.0f);
  conv_backward_direct(big, p.data(), x, dy, g_all.data(), &dx_all, shared);
  for (std::int64_t b = 0; b < x.cols(); ++b) {
    // The smaller layer leaves other sizes and values in the scratch in between.
    Matrix ys, one, dx_one;
    conv_forward_direct(small, p.data(), random_matrix(small.in_shape().size(), 1, 54), ys, shared);
    conv_forward_direct(big, p.data(), x.col(b), one, shared);
    EXPECT_EQ(std::memcmp(one.data(), all.col(b).data(), sizeof(float) * one.size()), 0) << b;
    std::vector<float> g(p.size(), 0.0f);
    conv_backward_direct(big, p.data(), x.col(b), dy.col(b), g.data(), &dx_one, shared);
    EXPECT_EQ(std::memcmp(dx_one.data(), dx_all.col(b).data(), sizeof(float) * dx_one.size()), 0)
        << b;
  }
}

TEST(ConvDirect, RejectsShapesAndSizesItCannotTake) {
  ParamLayout layout;
  Conv2d narrow(layout, "n", {6, 6, 4}, 4, 3, 2);  // 4 output channels: not a vector
  Conv2d first(layout, "f", {6, 6, 4}, 32, 3, 2);  // fine, but no input gradient over 4 channels
  Conv2d wide(layout, "w", {6, 6, 8}, 40, 3, 2);   // 5 vectors: more than the kernels hold
  const std::vector<float> p = random_params(layout.size(), 61);
  ConvScratch scratch;
  Matrix y, dx;
  std::vector<float> g(p.size(), 0.0f);
  EXPECT_FALSE(direct_conv_fits(narrow, false));
  EXPECT_TRUE(direct_conv_fits(first, false));
  EXPECT_FALSE(direct_conv_fits(first, true));
  EXPECT_FALSE(direct_conv_fits(wide, false));
  try {
    conv_forward_direct(narrow, p.data(), random_matrix(144, 1, 62), y, scratch);
    FAIL() << "4 output channels accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("4 out"), std::string::npos) << e.what();
  }
  try {
    conv_forward_direct(first, p.data(), random_matrix(143, 1, 63), y, scratch);
    FAIL() << "143 input rows accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("143 rows, expected 144"), std::string::npos) << e.what();
  }
  const Matrix x = random_matrix(144, 2, 64);
  const Matrix dy = random_matrix(first.out_shape().size(), 2, 65);
  EXPECT_THROW(conv_backward_direct(first, p.data(), x, dy, g.data(), &dx, scratch),
               InvalidArgument);
  EXPECT_THROW(conv_backward_direct(first, p.data(), x, dy.leftCols(1), g.data(), nullptr, scratch),
               InvalidArgument);
  // Nothing was accumulated by the rejected calls.
  for (float v : g) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace shoal::nn
