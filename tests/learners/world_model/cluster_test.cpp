// k-means++ and NMI against hand-computed cases.
#include "learners/world_model/cluster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace shoal::wm {
namespace {

TEST(Nmi, IdenticalLabelingsGiveOneWhateverTheNames) {
  const std::vector<int32_t> u = {0, 0, 1, 1, 2, 2, 2};
  const std::vector<int32_t> v = {5, 5, 3, 3, 9, 9, 9};  // a renaming of u
  EXPECT_NEAR(normalized_mutual_information(u, u), 1.0, 1e-12);
  EXPECT_NEAR(normalized_mutual_information(u, v), 1.0, 1e-12);
  EXPECT_NEAR(normalized_mutual_information(u, v, NmiNorm::Arithmetic), 1.0, 1e-12);
}

TEST(Nmi, IndependentLabelingsGiveZero) {
  // Every (u, v) pair equally often: the joint is the product of the marginals.
  std::vector<int32_t> u, v;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 4; ++b)
      for (int r = 0; r < 5; ++r) u.push_back(a), v.push_back(b);
  EXPECT_NEAR(normalized_mutual_information(u, v), 0.0, 1e-12);
  // Large random labelings: close to 0.
  std::vector<int32_t> x(20000), y(20000);
  CounterRng rng(3, 0, 0, RngStream::Bench);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform_int(10), y[i] = rng.uniform_int(10);
  EXPECT_LT(normalized_mutual_information(x, y), 0.005);
}

TEST(Nmi, WorkedExample) {
  // u = [0,0,1,1], v = [0,0,0,1]. H(u) = ln 2; H(v) = -(3/4 ln 3/4 + 1/4 ln 1/4);
  // I = 1/2 ln(1/2 / (1/2 * 3/4)) + 1/4 ln(1/4 / (1/2 * 3/4)) + 1/4 ln(1/4 / (1/2 * 1/4)).
  const std::vector<int32_t> u = {0, 0, 1, 1}, v = {0, 0, 0, 1};
  const double hu = std::log(2.0), hv = -(0.75 * std::log(0.75) + 0.25 * std::log(0.25));
  const double mi =
      0.5 * std::log(0.5 / 0.375) + 0.25 * std::log(0.25 / 0.375) + 0.25 * std::log(0.25 / 0.125);
  EXPECT_NEAR(normalized_mutual_information(u, v), mi / std::sqrt(hu * hv), 1e-12);
  EXPECT_NEAR(normalized_mutual_information(u, v, NmiNorm::Arithmetic), mi / (0.5 * (hu + hv)),
              1e-12);
  EXPECT_NEAR(mi / std::sqrt(hu * hv), 0.3456, 1e-4);  // 0.2158 / sqrt(0.6931 * 0.5623)
}

TEST(Nmi, ConstantLabelingsAndBadInput) {
  const std::vector<int32_t> c = {1, 1, 1}, u = {0, 1, 2};
  EXPECT_EQ(normalized_mutual_information(c, c), 1.0);
  EXPECT_EQ(normalized_mutual_information(c, u), 0.0);
  EXPECT_THROW(normalized_mutual_information(c, std::vector<int32_t>{1, 1}), InvalidArgument);
  EXPECT_THROW(normalized_mutual_information(std::vector<int32_t>{}, std::vector<int32_t>{}),
               InvalidArgument);
  EXPECT_THROW(normalized_mutual_information(std::vector<int32_t>{-1}, std::vector<int32_t>{0}),
               InvalidArgument);
}

// Three well separated blobs in 2-D: k-means recovers them exactly (NMI 1), whatever the threads.
TEST(KMeans, RecoversSeparatedBlobs) {
  const float centers[3][2] = {{0, 0}, {10, 0}, {0, 10}};
  std::vector<float> pts;
  std::vector<int32_t> truth;
  CounterRng rng(1, 0, 0, RngStream::Bench);
  for (int i = 0; i < 300; ++i) {
    const int c = i % 3;
    pts.push_back(centers[c][0] + rng.uniform_float() - 0.5f);
    pts.push_back(centers[c][1] + rng.uniform_float() - 0.5f);
    truth.push_back(c);
  }
  KMeansConfig cfg;
  cfg.clusters = 3;
  cfg.restarts = 8;
  const auto a = kmeans(pts, 2, 300, cfg, {1, 0});
  const auto b = kmeans(pts, 2, 300, cfg, {2, 0});
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.inertia, b.inertia);
  EXPECT_NEAR(normalized_mutual_information(a.labels, truth), 1.0, 1e-12);
  // Inertia: each coordinate uniform in [-0.5, 0.5) around its center, variance 1/12 per axis.
  EXPECT_NEAR(a.inertia / 300, 2.0 / 12, 0.03);
}

TEST(KMeans, HandComputedOneDimensionalCase) {
  // Points 0, 1, 10, 11 with k = 2: centers 0.5 and 10.5, inertia 4 * 0.25 = 1.
  const std::vector<float> pts = {0, 1, 10, 11};
  KMeansConfig cfg;
  cfg.clusters = 2;
  cfg.restarts = 5;
  const auto r = kmeans(pts, 1, 4, cfg);
  EXPECT_DOUBLE_EQ(r.inertia, 1.0);
  EXPECT_EQ(r.labels[0], r.labels[1]);
  EXPECT_EQ(r.labels[2], r.labels[3]);
  EXPECT_NE(r.labels[0], r.labels[2]);
}

TEST(KMeans, BadInput) {
  const std::vector<float> pts = {0, 1, 2};
  KMeansConfig cfg;
  cfg.clusters = 4;
  EXPECT_THROW(kmeans(pts, 1, 3, cfg), InvalidArgument);  // fewer points than clusters
  cfg.clusters = 2;
  EXPECT_THROW(kmeans(pts, 2, 3, cfg), InvalidArgument);  // size mismatch
}

}  // namespace
}  // namespace shoal::wm
