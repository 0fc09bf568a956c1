// LSTM and GRU cells: a two-step unroll checked against finite differences for the parameters,
// the inputs and the initial state, and the GRU against its scalar formula.

#include <gtest/gtest.h>

#include "core/error.h"
#include "learners/nn/grad_check.h"
#include "learners/nn/gru.h"
#include "learners/nn/lstm.h"
#include "tests/learners/nn/nn_test_util.h"

namespace shoal::nn {
namespace {

using testing::random_matrix;
using testing::random_params;
using testing::weighted_sum;

constexpr float kEps = 1e-2f;
constexpr double kTolerance = 1e-2;

TEST(Lstm, TwoStepUnrollGradientsMatchFiniteDifferences) {
  const int in = 3, hidden = 4, batch = 2;
  ParamLayout layout;
  LstmCell cell(layout, "lstm", in, hidden);
  std::vector<float> p = random_params(layout.size(), 41);
  Matrix x0 = random_matrix(in, batch, 42), x1 = random_matrix(in, batch, 43);
  Matrix h0 = random_matrix(hidden, batch, 44), c0 = random_matrix(hidden, batch, 45);
  const Matrix rh = random_matrix(hidden, batch, 46), rc = random_matrix(hidden, batch, 47);
  // L = R_h . h2 + R_c . c2 after two steps.
  auto loss = [&] {
    LstmStep s0, s1;
    cell.forward(p.data(), x0, h0, c0, s0);
    cell.forward(p.data(), x1, s0.h, s0.c, s1);
    return weighted_sum(s1.h, rh) + weighted_sum(s1.c, rc);
  };
  LstmStep s0, s1;
  cell.forward(p.data(), x0, h0, c0, s0);
  cell.forward(p.data(), x1, s0.h, s0.c, s1);
  std::vector<float> g(p.size(), 0.0f);
  Matrix dx1, dh1, dc1, dx0, dh0, dc0;
  cell.backward(p.data(), s1, rh, rc, g.data(), &dx1, dh1, dc1);
  cell.backward(p.data(), s0, dh1, dc1, g.data(), &dx0, dh0, dc0);
  EXPECT_LT(check_gradients(p, g, loss, 1000, kEps).max_error, kTolerance);
  EXPECT_LT(check_gradients({x0.data(), 6}, {dx0.data(), 6}, loss, 100, kEps).max_error,
            kTolerance);
  EXPECT_LT(check_gradients({x1.data(), 6}, {dx1.data(), 6}, loss, 100, kEps).max_error,
            kTolerance);
  EXPECT_LT(check_gradients({h0.data(), 8}, {dh0.data(), 8}, loss, 100, kEps).max_error,
            kTolerance);
  EXPECT_LT(check_gradients({c0.data(), 8}, {dc0.data(), 8}, loss, 100, kEps).max_error,
            kTolerance);
}

TEST(Lstm, ForgetBiasStartsAtOne) {
  ParamLayout layout;
  LstmCell cell(layout, "lstm", 2, 3);
  std::vector<float> p(layout.size());
  cell.init(p, 1);
  const auto b = view(p.data(), layout.find("lstm.b"));
  EXPECT_EQ(b.middleRows(3, 3).sum(), 3.0f);
  EXPECT_EQ(b.topRows(3).sum() + b.bottomRows(6).sum(), 0.0f);
}

TEST(Gru, ForwardMatchesScalarFormula) {
  const int in = 2, hidden = 3;
  ParamLayout layout;
  GruCell cell(layout, "gru", in, hidden);
  std::vector<float> p = random_params(layout.size(), 51);
  const Matrix x = random_matrix(in, 1, 52), h = random_matrix(hidden, 1, 53);
  GruStep s;
  cell.forward(p.data(), x, h, s);
  auto w = [&](const TensorInfo& t, int i, int j) { return p[t.offset + j * t.rows + i]; };
  auto sig = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  std::vector<double> r(hidden), u(hidden);
  for (int i = 0; i < hidden; ++i) {
    double zr = w(cell.bg(), i, 0), zu = w(cell.bg(), hidden + i, 0);
    for (int j = 0; j < in; ++j) {
      zr += w(cell.wgx(), i, j) * x(j, 0);
      zu += w(cell.wgx(), hidden + i, j) * x(j, 0);
    }
    for (int j = 0; j < hidden; ++j) {
      zr += w(cell.wgh(), i, j) * h(j, 0);
      zu += w(cell.wgh(), hidden + i, j) * h(j, 0);
    }
    r[i] = sig(zr);
    u[i] = sig(zu);
  }
  for (int i = 0; i < hidden; ++i) {
    double zc = w(cell.bc(), i, 0);
    for (int j = 0; j < in; ++j) zc += w(cell.wcx(), i, j) * x(j, 0);
    for (int j = 0; j < hidden; ++j) zc += w(cell.wch(), i, j) * r[j] * h(j, 0);
    const double expect = u[i] * h(i, 0) + (1 - u[i]) * std::tanh(zc);
    EXPECT_NEAR(s.h(i, 0), expect, 1e-5);
  }
}

TEST(Gru, TwoStepUnrollGradientsMatchFiniteDifferences) {
  const int in = 4, hidden = 3, batch = 3;
  ParamLayout layout;
  GruCell cell(layout, "gru", in, hidden);
  std::vector<float> p = random_params(layout.size(), 61);
  Matrix x0 = random_matrix(in, batch, 62), x1 = random_matrix(in, batch, 63);
  Matrix h0 = random_matrix(hidden, batch, 64);
  const Matrix r = random_matrix(hidden, batch, 65);
  auto loss = [&] {
    GruStep s0, s1;
    cell.forward(p.data(), x0, h0, s0);
    cell.forward(p.data(), x1, s0.h, s1);
    return weighted_sum(s1.h, r);
  };
  GruStep s0, s1;
  cell.forward(p.data(), x0, h0, s0);
  cell.forward(p.data(), x1, s0.h, s1);
  std::vector<float> g(p.size(), 0.0f);
  Matrix dx1, dh1, dx0, dh0;
  cell.backward(p.data(), s1, r, g.data(), &dx1, dh1);
  cell.backward(p.data(), s0, dh1, g.data(), &dx0, dh0);
  EXPECT_LT(check_gradients(p, g, loss, 1000, kEps).max_error, kTolerance);
  EXPECT_LT(check_gradients({x0.data(), 12}, {dx0.data(), 12}, loss, 100, kEps).max_error,
            kTolerance);
  EXPECT_LT(check_gradients({h0.data(), 9}, {dh0.data(), 9}, loss, 100, kEps).max_error,
            kTolerance);
}

TEST(Recurrent, RejectsWrongStateShapes) {
  ParamLayout layout;
  GruCell gru(layout, "gru", 2, 3);
  LstmCell lstm(layout, "lstm", 2, 3);
  std::vector<float> p(layout.size());
  GruStep gs;
  LstmStep ls;
  EXPECT_THROW(gru.forward(p.data(), Matrix::Zero(2, 1), Matrix::Zero(4, 1), gs), InvalidArgument);
  EXPECT_THROW(
      lstm.forward(p.data(), Matrix::Zero(3, 1), Matrix::Zero(3, 1), Matrix::Zero(3, 1), ls),
      InvalidArgument);
}

}  // namespace
}  // namespace shoal::nn
