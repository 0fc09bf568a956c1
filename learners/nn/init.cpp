#include "learners/nn/init.h"

#include <cmath>
#include <numbers>

namespace shoal::nn {

// The tensor index is the "episode" word of the counter.
InitRng::InitRng(std::uint64_t seed, std::uint32_t tensor_index)
    : rng_(seed, tensor_index, 0, RngStream::Init) {}

float InitRng::uniform() { return rng_.uniform_float(); }

float InitRng::normal() {
  // Box-Muller on (0, 1] x [0, 1): the first uniform is shifted away from 0 for the log.
  const float u1 = 1.0f - uniform();
  const float u2 = uniform();
  return std::sqrt(-2.0f * std::log(u1)) * std::cos(2.0f * std::numbers::pi_v<float> * u2);
}

void init_zeros(std::span<float> params, const TensorInfo& t) { init_constant(params, t, 0.0f); }

void init_constant(std::span<float> params, const TensorInfo& t, float value) {
  view(params.data(), t).setConstant(value);
}

void init_normc(std::span<float> params, const TensorInfo& t, float std, std::uint64_t seed,
                std::uint32_t tensor_index) {
  InitRng rng(seed, tensor_index);
  MatrixMap w = view(params.data(), t);
  for (std::int64_t j = 0; j < w.cols(); ++j) {
    for (std::int64_t i = 0; i < w.rows(); ++i) w(i, j) = rng.normal();
  }
  // Each output unit (a row of the out x in weight) gets norm `std`.
  for (std::int64_t i = 0; i < w.rows(); ++i) {
    const float norm = w.row(i).norm();
    if (norm > 0) w.row(i) *= std / norm;
  }
}

void init_glorot_uniform(std::span<float> params, const TensorInfo& t, std::int64_t fan_in,
                         std::int64_t fan_out, std::uint64_t seed, std::uint32_t tensor_index) {
  InitRng rng(seed, tensor_index);
  const float a = std::sqrt(6.0f / static_cast<float>(fan_in + fan_out));
  MatrixMap w = view(params.data(), t);
  for (std::int64_t j = 0; j < w.cols(); ++j) {
    for (std::int64_t i = 0; i < w.rows(); ++i) w(i, j) = (2.0f * rng.uniform() - 1.0f) * a;
  }
}

}  // namespace shoal::nn
