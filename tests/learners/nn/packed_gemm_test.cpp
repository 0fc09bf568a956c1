// PackedLhs: the product with the packed left operand against a plain double-precision loop, for
// shapes that fill Eigen's register panels exactly and ones that leave remainders, and depths and
// row counts beyond one cache block; repacking replaces the matrix; misuse is an error.
#include "learners/nn/packed_gemm.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace shoal::nn {
namespace {

Matrix values(std::int64_t rows, std::int64_t cols, std::uint32_t seed) {
  Matrix m(rows, cols);
  std::uint32_t s = seed * 2654435761u + 3;
  for (std::int64_t i = 0; i < m.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    m.data()[i] = static_cast<float>(s >> 8) * 0x1.0p-23f - 1.0f;
  }
  return m;
}

void expect_product(std::int64_t m, std::int64_t k, std::int64_t n) {
  const Matrix a = values(m, k, 1), b = values(k, n, 2);
  PackedLhs p;
  p.pack(ConstMatrixMap(a.data(), m, k));
  Matrix c;
  p.multiply(b, c);
  ASSERT_EQ(c.rows(), m);
  ASSERT_EQ(c.cols(), n);
  for (std::int64_t j = 0; j < n; ++j)
    for (std::int64_t i = 0; i < m; ++i) {
      double want = 0, scale = 0;
      for (std::int64_t q = 0; q < k; ++q) {
        want += static_cast<double>(a(i, q)) * b(q, j);
        scale += std::abs(static_cast<double>(a(i, q)) * b(q, j));
      }
      ASSERT_NEAR(c(i, j), want, 1e-6 * scale + 1e-6)
          << m << "x" << k << "x" << n << " at (" << i << ", " << j << ")";
    }
}

TEST(PackedLhs, MatchesAPlainProduct) {
  expect_product(256, 300, 8);  // the acting pass's shape: whole register panels
  expect_product(37, 29, 5);    // remainders in every direction
  expect_product(1, 1, 1);
  expect_product(256, 2500, 3);  // several depth blocks
  expect_product(3000, 40, 17);  // several row blocks
}

TEST(PackedLhs, ReusedAndRepacked) {
  const Matrix a = values(40, 30, 4), a2 = values(20, 30, 5), b = values(30, 6, 6);
  PackedLhs p;
  p.pack(ConstMatrixMap(a.data(), 40, 30));
  Matrix c1, c2;
  p.multiply(b, c1);
  p.multiply(b.leftCols(3), c2);  // a block of columns, and the same packing again
  EXPECT_TRUE(c2.isApprox(c1.leftCols(3), 1e-6f));
  p.pack(ConstMatrixMap(a2.data(), 20, 30));
  p.multiply(b, c2);
  EXPECT_EQ(p.rows(), 20);
  EXPECT_TRUE(c2.isApprox(a2 * b, 1e-5f));
}

TEST(PackedLhs, MisuseIsAnError) {
  PackedLhs p;
  Matrix c;
  EXPECT_THROW(p.multiply(values(3, 2, 1), c), InvalidArgument);
  const Matrix a = values(4, 3, 1);
  EXPECT_THROW(p.pack(ConstMatrixMap(a.data(), 0, 3)), InvalidArgument);
  p.pack(ConstMatrixMap(a.data(), 4, 3));
  try {
    p.multiply(values(5, 2, 1), c);
    ADD_FAILURE() << "a 5-row right operand was multiplied by a 4 x 3 matrix";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("5 rows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shoal::nn
