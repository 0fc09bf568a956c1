// A3C pieces: n-step returns against hand-computed values, finite-difference checks of the
// composite A3C loss (policy, value, entropy through the whole policy network) and the ICM
// predictor loss with respect to every parameter, and the ICM's outputs against a plain
// re-computation from its weights.
//
// The checks use the world-model checks' floor (1e-3; an index's error is |a - n| / max(|a| +
// |n|, floor)) and a bound of 2e-2, and require every index with a zero analytic gradient to have
// a numeric one at the float noise level: with the old floor of 1e-2 and bound 3e-2 a parameter
// whose true gradient is below 3e-4 passed with a zero analytic gradient.
#include "learners/a3c/a3c_loss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "learners/a3c/networks.h"
#include "learners/nn/grad_check.h"

namespace shoal::a3c {
namespace {

TEST(A3cReturns, HandComputedWithTerminalsAndBootstrap) {
  // 3 steps x 2 envs, index t * 2 + b. Env 0 ends at t = 1; env 1 runs through.
  const std::vector<float> r = {0, 1, 1, 0, 0.5f, 2};
  const std::vector<std::uint8_t> d = {0, 0, 1, 0, 0, 0};
  const std::vector<float> boot = {10, 4};
  std::vector<float> out(6);
  n_step_returns(r, d, boot, 3, 2, 0.5f, out);
  // Env 0: R2 = 0.5 + 0.5 * 10 = 5.5; R1 = 1 (terminal: no bootstrap); R0 = 0 + 0.5 * 1 = 0.5.
  EXPECT_FLOAT_EQ(out[4], 5.5f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  // Env 1: R2 = 2 + 0.5 * 4 = 4; R1 = 0 + 0.5 * 4 = 2; R0 = 1 + 0.5 * 2 = 2.
  EXPECT_FLOAT_EQ(out[5], 4.0f);
  EXPECT_FLOAT_EQ(out[3], 2.0f);
  EXPECT_FLOAT_EQ(out[1], 2.0f);
}

TEST(A3cReturns, WrongSizesAreErrors) {
  std::vector<float> r(6), boot(2), out(6);
  std::vector<std::uint8_t> d(5);
  EXPECT_THROW(n_step_returns(r, d, boot, 3, 2, 0.99f, out), InvalidArgument);
}

// Deterministic inputs in [0, 1) (independent of test order, unlike Matrix::Random).
nn::Matrix inputs(std::int64_t rows, std::int64_t cols, std::uint32_t seed) {
  nn::Matrix m(rows, cols);
  std::uint32_t s = seed * 2654435761u + 1;
  for (std::int64_t i = 0; i < m.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    m.data()[i] = static_cast<float>(s >> 8) * 0x1.0p-24f;
  }
  return m;
}

A3cConfig small_config(Encoder e) {
  A3cConfig c;
  c.encoder = e;
  c.hidden = 7;
  c.mlp_hidden = 6;
  c.icm_hidden = 5;
  return c;
}

// Total A3C loss of two rollout steps through a policy network, for the gradient check.
struct PolicyProblem {
  PolicyProblem(Encoder e, bool lstm) : cfg(small_config(e)) {
    cfg.lstm = lstm;
    const nn::ImageShape image{8, 8, 2};
    const std::int64_t input = e == Encoder::Conv ? image.size() : 12;
    net = std::make_unique<PolicyNet>(layout, cfg, input, image, 4);
    params.assign(static_cast<std::size_t>(layout.size()), 0.0f);
    net->init(params, 3);
    // Logits far from uniform (the 0.01 init gives almost equal ones): scale their weights.
    const auto& w = layout.find("policy.logits.w");
    for (std::int64_t i = 0; i < w.size(); ++i) params[w.offset + i] *= 100.0f;
    for (int t = 0; t < 2; ++t) x.push_back(inputs(input, 3, 11 + t));
  }
  // The advantage R - V is a constant of the loss (a stop-gradient): the numeric side holds it
  // at its value at the unperturbed parameters, recorded by the call that computes gradients.
  // Env 1's episode ends after step 0, so with the LSTM core its state is reset (the mask
  // path) while envs 0 and 2 carry theirs into step 1 (back-propagation through time).
  double loss(std::vector<float>* grads) {
    A3cLossParts parts;
    double fixed_policy = 0;
    const std::vector<std::int32_t> actions[2] = {{0, 3, 1}, {2, 2, 0}};
    const std::vector<float> returns[2] = {{0.5f, -1.0f, 2.0f}, {1.0f, 0.0f, -0.5f}};
    const std::int64_t hidden = cfg.hidden;
    nn::Matrix h = nn::Matrix::Zero(hidden, 3), c = h;
    for (int t = 0; t < 2; ++t) {
      net->forward(params.data(), x[t], cache[t], &h, &c);
      if (cfg.lstm) {
        h = cache[t].lstm.h;
        c = cache[t].lstm.c;
        h.col(1).setZero();
        c.col(1).setZero();
      }
      a3c_step_loss(cache[t].log_probs, cache[t].value, actions[t], returns[t], 6, 0.5f, 0.3f,
                    parts, dlogits[t], dvalue[t], scratch);
      for (int b = 0; b < 3; ++b) {
        if (grads) adv[t][b] = returns[t][b] - cache[t].value(0, b);
        fixed_policy -= cache[t].log_probs(actions[t][b], b) * adv[t][b] / 6.0;
      }
    }
    if (grads) {
      nn::Matrix dh = nn::Matrix::Zero(hidden, 3), dc = dh;
      for (int t = 2; t-- > 0;) {
        net->backward(params.data(), x[t], cache[t], dlogits[t], dvalue[t], grads->data(), &dh,
                      &dc);
        dh.col(1).setZero();
        dc.col(1).setZero();
      }
    }
    return parts.total(0.5, 0.3) - parts.policy + fixed_policy;
  }
  double adv[2][3] = {};
  A3cConfig cfg;
  nn::ParamLayout layout;
  std::unique_ptr<PolicyNet> net;
  std::vector<float> params;
  std::vector<nn::Matrix> x;
  PolicyCache cache[2];
  nn::Matrix dlogits[2], dvalue[2], scratch;
};

// The gradient-check bounds (see the top of the file).
constexpr double kFloor = 1e-3, kMaxError = 2e-2, kNoise = 2e-5;

void expect_gradients_match(const nn::GradCheckResult& r) {
  EXPECT_GT(r.checked, 50);
  EXPECT_LT(r.max_error, kMaxError) << "worst index " << r.worst_index;
  EXPECT_LT(r.max_numeric_at_zero, kNoise);
}

void check_policy(Encoder e, bool lstm) {
  PolicyProblem p(e, lstm);
  std::vector<float> grads(p.params.size(), 0.0f);
  p.loss(&grads);
  expect_gradients_match(nn::check_gradients(
      p.params, grads, [&] { return p.loss(nullptr); }, 400, 1e-2f, kFloor));
}

TEST(A3cLoss, GradientOfCompositeLossMlp) { check_policy(Encoder::Mlp, false); }
TEST(A3cLoss, GradientOfCompositeLossConv) { check_policy(Encoder::Conv, false); }
TEST(A3cLoss, GradientOfCompositeLossLstmThroughTime) { check_policy(Encoder::Mlp, true); }
TEST(A3cLoss, GradientOfCompositeLossConvLstm) { check_policy(Encoder::Conv, true); }

TEST(A3cLoss, AZeroGradientForASmallTrueGradientIsCaught) {
  // A parameter whose true gradient is small but well above the noise, its analytic gradient
  // zeroed (a dropped term): the old bounds passed it, these do not.
  PolicyProblem p(Encoder::Mlp, true);
  std::vector<float> grads(p.params.size(), 0.0f);
  p.loss(&grads);
  std::int64_t small = -1;
  for (std::size_t i = 0; i < grads.size() && small < 0; ++i)
    if (std::abs(grads[i]) > 5e-5 && std::abs(grads[i]) < 2.5e-4)
      small = static_cast<std::int64_t>(i);
  ASSERT_GE(small, 0) << "no parameter with a gradient in (5e-5, 2.5e-4)";
  grads[small] = 0.0f;
  const auto one = [&](double floor) {
    return nn::check_gradients(
        std::span<float>(p.params).subspan(small, 1),
        std::span<const float>(grads).subspan(small, 1), [&] { return p.loss(nullptr); }, 1, 1e-2f,
        floor);
  };
  EXPECT_LT(one(1e-2).max_error, 3e-2);  // the old bounds: passes
  const auto r = one(kFloor);
  EXPECT_GT(r.max_error, kMaxError);
  EXPECT_GT(r.max_numeric_at_zero, kNoise);
}

TEST(A3cLoss, ValuesOfTheTerms) {
  // One sample, two actions, log-probs log(0.25), log(0.75); action 1, V = 1, R = 3.
  nn::Matrix lp(2, 1), v(1, 1), dl, dv, s;
  lp << std::log(0.25f), std::log(0.75f);
  v << 1.0f;
  A3cLossParts parts;
  const std::vector<std::int32_t> a = {1};
  const std::vector<float> ret = {3.0f};
  a3c_step_loss(lp, v, a, ret, 1, 0.5f, 0.01f, parts, dl, dv, s);
  EXPECT_NEAR(parts.policy, -std::log(0.75) * 2.0, 1e-6);
  EXPECT_NEAR(parts.value, 0.5 * 4.0, 1e-6);
  EXPECT_NEAR(parts.entropy, -(0.25 * std::log(0.25) + 0.75 * std::log(0.75)), 1e-6);
  EXPECT_NEAR(dv(0, 0), 0.5 * (1.0 - 3.0), 1e-6);
}

// The predictor loss weight * ((1 - beta) L_inv + beta L_fwd). The gradient checks use weight 1:
// the finite differences' float noise grows with the loss, and the weight is a plain factor
// (checked on its own below).
struct IcmProblem {
  explicit IcmProblem(Encoder e, double weight = 1) : cfg(small_config(e)) {
    cfg.predictor_weight = weight;
    cfg.beta = 0.2;
    const nn::ImageShape image{8, 8, 2};
    const std::int64_t input = e == Encoder::Conv ? image.size() : 12;
    net = std::make_unique<IcmNet>(layout, cfg, input, image, 4);
    params.assign(static_cast<std::size_t>(layout.size()), 0.0f);
    net->init(params, 5);
    obs = inputs(input, 6, 21);
  }
  double loss(std::vector<float>* grads) {
    const std::vector<std::int64_t> first = {0, 1, 2, 3}, second = {1, 2, 5, 4};
    const std::vector<std::int32_t> actions = {0, 3, 2, 1};
    const IcmOutput o =
        net->run(params.data(), obs, first, second, actions, grads ? grads->data() : nullptr);
    intrinsic = o.intrinsic;
    return cfg.predictor_weight * (0.8 * o.inverse_loss + 0.2 * o.forward_loss);
  }
  A3cConfig cfg;
  nn::ParamLayout layout;
  std::unique_ptr<IcmNet> net;
  std::vector<float> params, intrinsic;
  nn::Matrix obs;
};

void check_icm(Encoder e) {
  IcmProblem p(e);
  std::vector<float> grads(p.params.size(), 0.0f);
  const double l = p.loss(&grads);
  EXPECT_GT(l, 0);
  expect_gradients_match(nn::check_gradients(
      p.params, grads, [&] { return p.loss(nullptr); }, 400, 1e-2f, kFloor));
}

TEST(IcmLoss, GradientOfPredictorLossMlp) { check_icm(Encoder::Mlp); }
TEST(IcmLoss, GradientOfPredictorLossConv) { check_icm(Encoder::Conv); }

TEST(IcmLoss, PredictorWeightScalesTheGradient) {
  IcmProblem one(Encoder::Mlp, 1), ten(Encoder::Mlp, 10);
  std::vector<float> g1(one.params.size(), 0.0f), g10(ten.params.size(), 0.0f);
  one.loss(&g1);
  ten.loss(&g10);
  double norm = 0;
  for (std::size_t i = 0; i < g1.size(); ++i) {
    EXPECT_NEAR(g10[i], 10 * g1[i], 1e-5 * (1 + std::abs(g10[i]))) << i;
    norm += std::abs(g1[i]);
  }
  EXPECT_GT(norm, 0);
}

// The ICM recomputed in double from its weights, with plain loops: phi = ELU(W x + b) per
// observation; forward model f = W2 ReLU(W1 [phi1; onehot a] + b1) + b2; inverse model logits
// = V2 ReLU(V1 [phi1; phi2] + c1) + c2.
struct PlainIcm {
  const nn::ParamLayout& layout;
  const std::vector<float>& p;
  std::vector<double> dense(const std::string& name, const std::vector<double>& x) const {
    const auto& w = layout.find(name + ".w");
    const auto& b = layout.find(name + ".b");
    std::vector<double> y(static_cast<std::size_t>(w.rows));
    for (std::int64_t i = 0; i < w.rows; ++i) {
      double acc = p[b.offset + i];
      for (std::int64_t j = 0; j < w.cols; ++j) acc += p[w.offset + j * w.rows + i] * x[j];
      y[i] = acc;
    }
    return y;
  }
  static std::vector<double> relu(std::vector<double> v) {
    for (double& x : v) x = std::max(x, 0.0);
    return v;
  }
  static std::vector<double> cat(std::vector<double> a, const std::vector<double>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }
};

TEST(IcmLoss, OutputsMatchAPlainRecomputation) {
  IcmProblem p(Encoder::Mlp);
  const double eta = 0.37;  // not the default, so that a missing or wrong eta shows
  {
    // Rebuild the net with this eta over the same layout (same names, same parameters).
    p.cfg.eta = eta;
    nn::ParamLayout layout;
    p.net = std::make_unique<IcmNet>(layout, p.cfg, 12, nn::ImageShape{8, 8, 2}, 4);
    ASSERT_EQ(layout.size(), p.layout.size());
  }
  const std::vector<std::int64_t> first = {0, 1, 2, 3}, second = {1, 2, 5, 4};
  const std::vector<std::int32_t> actions = {0, 3, 2, 1};
  const IcmOutput o = p.net->run(p.params.data(), p.obs, first, second, actions, nullptr);

  const PlainIcm plain{p.layout, p.params};
  std::vector<std::vector<double>> phi;
  for (std::int64_t c = 0; c < p.obs.cols(); ++c) {
    std::vector<double> x(static_cast<std::size_t>(p.obs.rows()));
    for (std::int64_t r = 0; r < p.obs.rows(); ++r) x[r] = p.obs(r, c);
    auto h = plain.dense("icm.enc.dense1", x);
    for (double& v : h) v = v > 0 ? v : std::expm1(v);  // ELU
    phi.push_back(h);
  }
  double forward = 0, inverse = 0;
  ASSERT_EQ(o.intrinsic.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    std::vector<double> onehot(4, 0.0);
    onehot[actions[k]] = 1;
    const auto f = plain.dense(
        "icm.fwd2", PlainIcm::relu(plain.dense("icm.fwd1", PlainIcm::cat(phi[first[k]], onehot))));
    double e = 0;
    for (std::size_t j = 0; j < f.size(); ++j)
      e += 0.5 * (f[j] - phi[second[k]][j]) * (f[j] - phi[second[k]][j]);
    EXPECT_NEAR(o.intrinsic[k], eta * e, 1e-5 * (1 + eta * e)) << k;
    forward += e / 4;
    const auto logits = plain.dense(
        "icm.inv2",
        PlainIcm::relu(plain.dense("icm.inv1", PlainIcm::cat(phi[first[k]], phi[second[k]]))));
    double lse = 0;
    for (double l : logits) lse += std::exp(l);
    inverse += (std::log(lse) - logits[actions[k]]) / 4;
  }
  EXPECT_GT(forward, 1e-3);  // a non-trivial prediction error
  EXPECT_NEAR(o.forward_loss, forward, 1e-5 * (1 + forward));
  EXPECT_NEAR(o.inverse_loss, inverse, 1e-5 * (1 + inverse));
}

}  // namespace
}  // namespace shoal::a3c
