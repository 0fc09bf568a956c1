// The feed-forward policy's backward pass over a whole rollout (the trainer's): the per-step
// caches gathered into one batch and one backward pass give the gradient of the per-step passes
// summed, for the conv and the MLP encoder; what cannot be gathered is an error.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "learners/a3c/networks.h"

namespace shoal::a3c {
namespace {

// Deterministic values in [-1, 1).
nn::Matrix values(std::int64_t rows, std::int64_t cols, std::uint32_t seed) {
  nn::Matrix m(rows, cols);
  std::uint32_t s = seed * 2654435761u + 7;
  for (std::int64_t i = 0; i < m.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    m.data()[i] = static_cast<float>(s >> 8) * 0x1.0p-23f - 1.0f;
  }
  return m;
}

struct Policy {
  explicit Policy(Encoder e, bool lstm = false) {
    cfg.encoder = e;
    cfg.lstm = lstm;
    cfg.hidden = 9;
    cfg.mlp_hidden = 6;
    input = e == Encoder::Conv ? image.size() : 12;
    net = std::make_unique<PolicyNet>(layout, cfg, input, image, 4);
    params.assign(static_cast<std::size_t>(layout.size()), 0.0f);
    net->init(params, 5);
  }
  A3cConfig cfg;
  nn::ImageShape image{9, 7, 2};
  std::int64_t input = 0;
  nn::ParamLayout layout;
  std::unique_ptr<PolicyNet> net;
  std::vector<float> params;
};

void expect_batched_equals_summed(Encoder e) {
  Policy p(e);
  constexpr int kSteps = 4, kEnvs = 3;
  const nn::Matrix x = values(p.input, kSteps * kEnvs, 1);
  std::vector<PolicyCache> caches(kSteps);
  std::vector<float> summed(p.params.size(), 0.0f), batched(p.params.size(), 0.0f);
  const nn::Matrix dlogits = values(4, kSteps * kEnvs, 2), dvalue = values(1, kSteps * kEnvs, 3);
  for (int t = 0; t < kSteps; ++t)
    p.net->forward(p.params.data(), x.middleCols(t * kEnvs, kEnvs), caches[t]);
  for (int t = kSteps; t-- > 0;) {
    nn::Matrix dl = dlogits.middleCols(t * kEnvs, kEnvs), dv = dvalue.middleCols(t * kEnvs, kEnvs);
    p.net->backward(p.params.data(), x.middleCols(t * kEnvs, kEnvs), caches[t], dl, dv,
                    summed.data());
  }
  PolicyCache all;
  gather_caches(caches, all);
  nn::Matrix dl = dlogits, dv = dvalue;
  p.net->backward(p.params.data(), x, all, dl, dv, batched.data());

  double largest = 0;
  for (std::size_t i = 0; i < summed.size(); ++i) {
    largest = std::max(largest, std::abs(static_cast<double>(summed[i])));
    EXPECT_NEAR(batched[i], summed[i], 1e-5 * (1 + std::abs(summed[i]))) << "parameter " << i;
  }
  EXPECT_GT(largest, 1e-2);  // a gradient that is not all zeros
  // Every parameter tensor receives a gradient.
  for (const auto& t : p.layout.tensors()) {
    double sum = 0;
    for (std::int64_t i = 0; i < t.size(); ++i) sum += std::abs(batched[t.offset + i]);
    EXPECT_GT(sum, 0) << t.name;
  }
}

TEST(A3cBatchedBackward, ConvEncoderGivesTheSummedPerStepGradient) {
  expect_batched_equals_summed(Encoder::Conv);
}

TEST(A3cBatchedBackward, MlpEncoderGivesTheSummedPerStepGradient) {
  expect_batched_equals_summed(Encoder::Mlp);
}

TEST(A3cBatchedBackward, WhatCannotBeGatheredIsAnError) {
  PolicyCache all;
  EXPECT_THROW(gather_caches({}, all), InvalidArgument);

  Policy ff(Encoder::Mlp);
  std::vector<PolicyCache> steps(2);
  ff.net->forward(ff.params.data(), values(ff.input, 3, 1), steps[0]);
  ff.net->forward(ff.params.data(), values(ff.input, 2, 2), steps[1]);
  try {
    gather_caches(steps, all);
    ADD_FAILURE() << "steps of 3 and 2 columns were gathered";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("step 1's"), std::string::npos) << e.what();
  }

  Policy lstm(Encoder::Mlp, true);
  std::vector<PolicyCache> one(1);
  const nn::Matrix h = nn::Matrix::Zero(lstm.cfg.hidden, 2), c = h;
  lstm.net->forward(lstm.params.data(), values(lstm.input, 2, 3), one[0], &h, &c);
  EXPECT_THROW(gather_caches(one, all), InvalidArgument);
}

}  // namespace
}  // namespace shoal::a3c
