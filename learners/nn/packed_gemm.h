#pragma once
// A left GEMM operand packed once and multiplied by many right operands.
//
// Eigen packs both operands of every product into its kernel's panel layout. When the left one is
// a weight matrix and the right one a few columns (the acting pass: a 256-row encoder weight times
// 8 observations per env step), packing the weights costs about as much as the multiplication,
// and the weights stay the same for a whole rollout. PackedLhs packs them once, with Eigen's own
// packing routine and cache blocking, and runs Eigen's GEBP kernel on each right operand.

#include <Eigen/Core>
#include <vector>

#include "learners/nn/tensor.h"

namespace shoal::nn {

class PackedLhs {
 public:
  // Packs a (m x k); a later pack replaces it. InvalidArgument for an empty matrix.
  void pack(const ConstMatrixMap& a);
  bool packed() const { return rows_ > 0; }
  std::int64_t rows() const { return rows_; }
  std::int64_t depth() const { return depth_; }
  // c = a * b for b (k x n), c resized to (m x n). InvalidArgument when nothing was packed or b
  // has the wrong number of rows.
  void multiply(const ConstRef& b, Matrix& c) const;

 private:
  using Aligned = std::vector<float, Eigen::aligned_allocator<float>>;
  std::int64_t rows_ = 0, depth_ = 0, kc_ = 0, mc_ = 0;
  Aligned blocks_;       // the (mc x kc) panels, row block by row block, depth block by block
  mutable Aligned rhs_;  // scratch: one packed (kc x n) block of b
};

}  // namespace shoal::nn
