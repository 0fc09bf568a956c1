// Linear, Conv2d and activations: forward against direct scalar formulas, backward against
// finite differences.

#include <gtest/gtest.h>

#include "core/error.h"
#include "learners/nn/activations.h"
#include "learners/nn/conv2d.h"
#include "learners/nn/grad_check.h"
#include "learners/nn/init.h"
#include "learners/nn/linear.h"
#include "tests/learners/nn/nn_test_util.h"

namespace shoal::nn {
namespace {

using testing::random_matrix;
using testing::random_params;
using testing::weighted_sum;

// Finite differences in float: eps 1e-2 keeps the rounding of a loss of order 10 below 1e-3 of
// the gradient; the curvature error of these smooth functions is O(eps^2).
constexpr float kEps = 1e-2f;
constexpr double kTolerance = 1e-2;

TEST(Linear, ForwardMatchesScalarFormula) {
  ParamLayout layout;
  Linear fc(layout, "fc", 3, 2);
  std::vector<float> p = random_params(layout.size(), 1);
  const Matrix x = random_matrix(3, 4, 2);
  Matrix y;
  fc.forward(p.data(), x, y);
  ASSERT_EQ(y.rows(), 2);
  ASSERT_EQ(y.cols(), 4);
  for (int b = 0; b < 4; ++b) {
    for (int o = 0; o < 2; ++o) {
      float expect = p[fc.bias().offset + o];
      for (int i = 0; i < 3; ++i) expect += p[fc.weight().offset + i * 2 + o] * x(i, b);
      EXPECT_NEAR(y(o, b), expect, 1e-6f);
    }
  }
}

TEST(Linear, GradientsMatchFiniteDifferences) {
  ParamLayout layout;
  Linear fc(layout, "fc", 5, 3);
  std::vector<float> p = random_params(layout.size(), 3);
  Matrix x = random_matrix(5, 6, 4);
  const Matrix r = random_matrix(3, 6, 5);
  std::vector<float> g(p.size(), 0.0f);
  Matrix dx;
  fc.backward(p.data(), x, r, g.data(), &dx);
  auto loss = [&] {
    Matrix y;
    fc.forward(p.data(), x, y);
    return weighted_sum(y, r);
  };
  EXPECT_LT(check_gradients(p, g, loss, 1000, kEps).max_error, kTolerance);
  EXPECT_LT(check_gradients({x.data(), 30}, {dx.data(), 30}, loss, 1000, kEps).max_error,
            kTolerance);
}

TEST(Linear, BackwardAccumulatesIntoGradients) {
  ParamLayout layout;
  Linear fc(layout, "fc", 2, 2);
  std::vector<float> p = random_params(layout.size(), 6);
  const Matrix x = random_matrix(2, 3, 7);
  const Matrix r = random_matrix(2, 3, 8);
  std::vector<float> once(p.size(), 0.0f), twice(p.size(), 0.0f);
  fc.backward(p.data(), x, r, once.data(), nullptr);
  fc.backward(p.data(), x, r, twice.data(), nullptr);
  fc.backward(p.data(), x, r, twice.data(), nullptr);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_FLOAT_EQ(twice[i], 2 * once[i]);
}

// A direct 7-loop convolution with SAME padding, the reference for the im2col + GEMM kernel.
Matrix direct_conv(const Conv2d& conv, const std::vector<float>& p, const Matrix& x, int k,
                   int stride) {
  const ImageShape in = conv.in_shape(), out = conv.out_shape();
  const int pad_h = std::max<int>((out.height - 1) * stride + k - in.height, 0) / 2;
  const int pad_w = std::max<int>((out.width - 1) * stride + k - in.width, 0) / 2;
  Matrix y(out.size(), x.cols());
  for (int b = 0; b < x.cols(); ++b) {
    for (int oy = 0; oy < out.height; ++oy) {
      for (int ox = 0; ox < out.width; ++ox) {
        for (int co = 0; co < out.channels; ++co) {
          double acc = p[conv.bias().offset + co];
          for (int ky = 0; ky < k; ++ky) {
            for (int kx = 0; kx < k; ++kx) {
              const int iy = oy * stride - pad_h + ky, ix = ox * stride - pad_w + kx;
              if (iy < 0 || iy >= in.height || ix < 0 || ix >= in.width) continue;
              for (int ci = 0; ci < in.channels; ++ci) {
                const int col = (ky * k + kx) * in.channels + ci;
                acc += p[conv.weight().offset + col * out.channels + co] *
                       x((iy * in.width + ix) * in.channels + ci, b);
              }
            }
          }
          y((oy * out.width + ox) * out.channels + co, b) = static_cast<float>(acc);
        }
      }
    }
  }
  return y;
}

TEST(Conv2d, SamePaddingShapesOfTheSpecNetworks) {
  // The A3C encoder (42 -> 21 -> 11 -> 6 -> 3, 288 features) and the world-model encoder
  // (28 -> 14 -> 7 -> 4).
  ParamLayout layout;
  ImageShape s{42, 42, 4};
  for (int i = 0; i < 4; ++i) s = Conv2d(layout, "a" + std::to_string(i), s, 32, 3, 2).out_shape();
  EXPECT_EQ(s, (ImageShape{3, 3, 32}));
  EXPECT_EQ(s.size(), 288);
  s = {28, 28, 1};
  for (int i = 0; i < 3; ++i) s = Conv2d(layout, "w" + std::to_string(i), s, 32, 5, 2).out_shape();
  EXPECT_EQ(s, (ImageShape{4, 4, 32}));
}

TEST(Conv2d, ForwardMatchesDirectConvolution) {
  for (auto [h, w, k, stride] :
       {std::array{7, 6, 3, 2}, {5, 5, 5, 2}, {6, 6, 3, 1}, {4, 7, 2, 3}}) {
    ParamLayout layout;
    Conv2d conv(layout, "c", {h, w, 3}, 4, k, stride);
    std::vector<float> p = random_params(layout.size(), 11);
    const Matrix x = random_matrix(h * w * 3, 3, 12);
    Matrix y, cols;
    conv.forward(p.data(), x, y, cols);
    const Matrix ref = direct_conv(conv, p, x, k, stride);
    ASSERT_EQ(y.rows(), ref.rows());
    EXPECT_LT((y - ref).cwiseAbs().maxCoeff(), 1e-5f)
        << h << "x" << w << " k" << k << " s" << stride;
  }
}

TEST(Conv2d, GradientsMatchFiniteDifferences) {
  ParamLayout layout;
  Conv2d conv(layout, "c", {6, 5, 2}, 3, 3, 2);
  std::vector<float> p = random_params(layout.size(), 13);
  Matrix x = random_matrix(60, 2, 14);
  const Matrix r = random_matrix(conv.out_shape().size(), 2, 15);
  Matrix y, cols, dx, dcols;
  conv.forward(p.data(), x, y, cols);
  std::vector<float> g(p.size(), 0.0f);
  conv.backward(p.data(), cols, r, g.data(), &dx, dcols);
  auto loss = [&] {
    Matrix yy, cc;
    conv.forward(p.data(), x, yy, cc);
    return weighted_sum(yy, r);
  };
  EXPECT_LT(check_gradients(p, g, loss, 1000, kEps).max_error, kTolerance);
  EXPECT_LT(check_gradients({x.data(), 120}, {dx.data(), 120}, loss, 1000, kEps).max_error,
            kTolerance);
}

TEST(Conv2d, ChwToHwcReordersChannels) {
  // Two channels of a 1x2 image: CHW [a0 a1 | b0 b1] becomes HWC [a0 b0 a1 b1].
  const float chw[] = {1, 2, 10, 20};
  Matrix hwc;
  chw_to_hwc(chw, {1, 2, 2}, 1, hwc);
  EXPECT_EQ(hwc(0, 0), 1);
  EXPECT_EQ(hwc(1, 0), 10);
  EXPECT_EQ(hwc(2, 0), 2);
  EXPECT_EQ(hwc(3, 0), 20);
}

TEST(Conv2d, RejectsWrongInputRows) {
  ParamLayout layout;
  Conv2d conv(layout, "c", {4, 4, 1}, 2, 3, 2);
  std::vector<float> p(layout.size());
  Matrix y, cols;
  EXPECT_THROW(conv.forward(p.data(), Matrix::Zero(15, 1), y, cols), InvalidArgument);
}

class ActivationGrad : public ::testing::TestWithParam<Activation> {};

TEST_P(ActivationGrad, MatchesFiniteDifferences) {
  Matrix x = testing::away_from_zero(4, 5, 21);
  const Matrix r = random_matrix(4, 5, 22);
  Matrix y = x;
  activate(GetParam(), y);
  Matrix dx = r;
  activation_backward(GetParam(), y, dx);
  auto loss = [&] {
    Matrix yy = x;
    activate(GetParam(), yy);
    return weighted_sum(yy, r);
  };
  EXPECT_LT(check_gradients({x.data(), 20}, {dx.data(), 20}, loss, 100, 1e-3f).max_error,
            kTolerance);
}

INSTANTIATE_TEST_SUITE_P(All, ActivationGrad,
                         ::testing::Values(Activation::Identity, Activation::Relu, Activation::Elu,
                                           Activation::Tanh, Activation::Sigmoid));

TEST(Activations, ValuesMatchDefinitions) {
  Matrix x(1, 3);
  x << -2.0f, 0.5f, 3.0f;
  Matrix e = x, s = x, r = x;
  activate(Activation::Elu, e);
  activate(Activation::Sigmoid, s);
  activate(Activation::Relu, r);
  EXPECT_FLOAT_EQ(e(0, 0), std::exp(-2.0f) - 1.0f);
  EXPECT_FLOAT_EQ(e(0, 2), 3.0f);
  EXPECT_FLOAT_EQ(s(0, 1), 1.0f / (1.0f + std::exp(-0.5f)));
  EXPECT_EQ(r(0, 0), 0.0f);
}

TEST(Softmax, ColumnsSumToOneAndLargeLogitsStayFinite) {
  Matrix z(3, 2);
  z << 1000, 1, 1001, 2, 999, 3;
  Matrix p;
  softmax(z, p);
  EXPECT_TRUE(p.allFinite());
  EXPECT_NEAR(p.col(0).sum(), 1.0f, 1e-6f);
  EXPECT_NEAR(p(1, 0), 1.0 / (std::exp(-1.0) + 1.0 + std::exp(-2.0)), 1e-6);
}

TEST(Softmax, LogSoftmaxGradientMatchesFiniteDifferences) {
  Matrix z = random_matrix(5, 3, 31, 2.0f);
  const Matrix r = random_matrix(5, 3, 32);
  Matrix lp, dz;
  log_softmax(z, lp);
  log_softmax_backward(lp, r, dz);
  auto loss = [&] {
    Matrix l;
    log_softmax(z, l);
    return weighted_sum(l, r);
  };
  EXPECT_LT(check_gradients({z.data(), 15}, {dz.data(), 15}, loss, 100, 1e-3f).max_error,
            kTolerance);
}

TEST(Init, NormcGivesEachOutputUnitTheRequestedNorm) {
  ParamLayout layout;
  Linear fc(layout, "fc", 50, 4);
  std::vector<float> p(layout.size(), 9.0f);
  fc.init_normc(p, 0.01f, 5);
  const auto w = view(p.data(), fc.weight());
  for (int o = 0; o < 4; ++o) EXPECT_NEAR(w.row(o).norm(), 0.01f, 1e-6f);
  EXPECT_EQ(view(p.data(), fc.bias()).norm(), 0.0f);
}

TEST(Init, GlorotIsBoundedAndDependsOnlyOnTheSeed) {
  ParamLayout layout;
  Linear fc(layout, "fc", 30, 20);
  std::vector<float> a(layout.size()), b(layout.size()), c(layout.size());
  fc.init_glorot(a, 1);
  fc.init_glorot(b, 1);
  fc.init_glorot(c, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const float bound = std::sqrt(6.0f / 50.0f);
  const auto w = view(a.data(), fc.weight());
  EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.8f * bound);
  EXPECT_NEAR(w.mean(), 0.0f, 0.05f);
}

TEST(ParamLayout, AlignsTensorsAndRejectsDuplicates) {
  ParamLayout layout;
  layout.add("a", 3, 1);
  layout.add("b", 2, 2);
  EXPECT_EQ(layout.tensor(1).offset, 16);
  EXPECT_EQ(layout.parameter_count(), 7);
  EXPECT_THROW(layout.add("a", 1, 1), InvalidArgument);
  EXPECT_THROW(layout.add("z", 0, 1), InvalidArgument);
  EXPECT_THROW(layout.find("missing"), InvalidArgument);
}

}  // namespace
}  // namespace shoal::nn
