#pragma once
// Helpers for the neural-network tests: deterministic random matrices and a scalar test loss
// L = sum(R .* y) whose gradient with respect to y is R.

#include <cstdint>

#include "core/rng.h"
#include "learners/nn/tensor.h"

namespace shoal::nn::testing {

// Uniform in [-scale, scale), from a fixed seed.
inline Matrix random_matrix(std::int64_t rows, std::int64_t cols, std::uint64_t seed,
                            float scale = 1.0f) {
  CounterRng rng(seed, 0, 0, RngStream::Bench);
  Matrix m(rows, cols);
  for (std::int64_t j = 0; j < cols; ++j) {
    for (std::int64_t i = 0; i < rows; ++i) m(i, j) = (2.0f * rng.uniform_float() - 1.0f) * scale;
  }
  return m;
}

// Uniform values kept at least `gap` away from zero (for activations with a kink at 0).
inline Matrix away_from_zero(std::int64_t rows, std::int64_t cols, std::uint64_t seed,
                             float gap = 0.1f) {
  Matrix m = random_matrix(rows, cols, seed);
  return (m.array() >= 0).select(m.array() + gap, m.array() - gap).matrix();
}

inline double weighted_sum(const Matrix& y, const Matrix& r) {
  return (y.cast<double>().array() * r.cast<double>().array()).sum();
}

// Parameter array of a layout filled with small random values.
inline std::vector<float> random_params(std::int64_t size, std::uint64_t seed, float scale = 0.5f) {
  Matrix m = random_matrix(size, 1, seed, scale);
  return std::vector<float>(m.data(), m.data() + size);
}

}  // namespace shoal::nn::testing
