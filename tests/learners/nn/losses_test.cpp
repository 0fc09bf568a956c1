// Losses: values against hand-computed cases, gradients against finite differences, weights and
// bad labels.

#include "learners/nn/losses.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "learners/nn/grad_check.h"
#include "tests/learners/nn/nn_test_util.h"

namespace shoal::nn {
namespace {

using testing::random_matrix;

TEST(CrossEntropy, UniformLogitsGiveLogK) {
  const std::vector<std::int32_t> labels{0, 3};
  EXPECT_NEAR(cross_entropy_with_logits(Matrix::Zero(4, 2), labels, {}, nullptr), std::log(4.0),
              1e-6);
}

TEST(CrossEntropy, GradientMatchesFiniteDifferencesWithWeights) {
  Matrix z = random_matrix(5, 4, 71, 2.0f);
  const std::vector<std::int32_t> labels{4, 0, 2, 2};
  const std::vector<float> weights{0.5f, 0.0f, 2.0f, 1.0f};
  Matrix dz;
  cross_entropy_with_logits(z, labels, weights, &dz);
  auto loss = [&] { return double(cross_entropy_with_logits(z, labels, weights, nullptr)); };
  EXPECT_LT(check_gradients({z.data(), 20}, {dz.data(), 20}, loss, 100, 1e-2f).max_error, 1e-2);
  // A zero weight masks its column entirely.
  EXPECT_EQ(dz.col(1).cwiseAbs().sum(), 0.0f);
}

TEST(CrossEntropy, RejectsLabelsOutOfRange) {
  const std::vector<std::int32_t> labels{0, 4};
  EXPECT_THROW(cross_entropy_with_logits(Matrix::Zero(4, 2), labels, {}, nullptr), InvalidArgument);
  const std::vector<std::int32_t> short_labels{0};
  EXPECT_THROW(cross_entropy_with_logits(Matrix::Zero(4, 2), short_labels, {}, nullptr),
               InvalidArgument);
}

TEST(Bce, MatchesDefinitionAndStaysFiniteForLargeLogits) {
  Matrix z(1, 3), t(1, 3);
  z << 0.3f, -50.0f, 80.0f;
  t << 1.0f, 0.0f, 0.0f;
  const double p = 1.0 / (1.0 + std::exp(-0.3));
  const double expect = (-std::log(p) + std::log1p(std::exp(-50.0)) + 80.0) / 3.0;
  EXPECT_NEAR(bce_with_logits(z, t, {}, nullptr), expect, 1e-4);
}

TEST(Bce, GradientMatchesFiniteDifferences) {
  Matrix z = random_matrix(2, 5, 81, 3.0f);
  Matrix t = (random_matrix(2, 5, 82).array() > 0).cast<float>().matrix();
  Matrix dz;
  bce_with_logits(z, t, {}, &dz);
  auto loss = [&] { return double(bce_with_logits(z, t, {}, nullptr)); };
  EXPECT_LT(check_gradients({z.data(), 10}, {dz.data(), 10}, loss, 100, 1e-2f).max_error, 1e-2);
}

TEST(Mse, ValueAndGradientsOnBothSides) {
  Matrix p(2, 1), t(2, 1);
  p << 1.0f, 3.0f;
  t << 0.0f, 1.0f;
  Matrix dp, dt;
  EXPECT_FLOAT_EQ(mean_squared_error(p, t, {}, &dp, &dt), 2.5f);
  EXPECT_FLOAT_EQ(dp(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(dp(1, 0), 2.0f);
  EXPECT_FLOAT_EQ(dt(1, 0), -2.0f);
  Matrix a = random_matrix(3, 4, 91), b = random_matrix(3, 4, 92);
  const std::vector<float> w{1.0f, 0.0f, 0.25f, 3.0f};
  mean_squared_error(a, b, w, &dp, &dt);
  auto loss = [&] { return double(mean_squared_error(a, b, w, nullptr, nullptr)); };
  EXPECT_LT(check_gradients({a.data(), 12}, {dp.data(), 12}, loss, 100, 1e-2f).max_error, 1e-2);
  EXPECT_LT(check_gradients({b.data(), 12}, {dt.data(), 12}, loss, 100, 1e-2f).max_error, 1e-2);
}

TEST(Losses, RejectMismatchedShapesAndWeights) {
  const std::vector<float> w{1.0f};
  EXPECT_THROW(mean_squared_error(Matrix::Zero(2, 2), Matrix::Zero(2, 3), {}, nullptr, nullptr),
               InvalidArgument);
  EXPECT_THROW(bce_with_logits(Matrix::Zero(1, 2), Matrix::Zero(1, 2), w, nullptr),
               InvalidArgument);
}

}  // namespace
}  // namespace shoal::nn
