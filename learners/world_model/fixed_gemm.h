#pragma once
// A matrix product whose every output element is summed in one fixed order, whatever the batch.
//
// out(:, j) = W * x(:, j): each element is acc = fma(W(i, k), x(k, j), acc) for k = 0..K-1,
// starting from 0. The vector body (AVX-512 / AVX2 registers over rows, several columns sharing
// each loaded weight vector) and the scalar remainder perform that same recipe, so a column's
// result depends only on W and that column: a batch of B columns gives bitwise the same result
// as B one-column products, in any chunking or thread split. Eigen's products do not promise
// this (a one-column product takes its gemv path, which sums in another order).

#include <cstdint>

namespace shoal::wm {

// W is (m x k) column-major with leading dimension ldw (>= m); x (k x n) with leading dimension
// ldx; out (m x n) with leading dimension ldo. out is overwritten.
void fixed_gemm(const float* w, std::int64_t m, std::int64_t k, std::int64_t ldw, const float* x,
                std::int64_t ldx, std::int64_t n, float* out, std::int64_t ldo);

}  // namespace shoal::wm
