#include "learners/nn/packed_gemm.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace shoal::nn {
namespace {

using Index = Eigen::Index;
using Traits = Eigen::internal::gebp_traits<float, float>;
using LhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;
using RhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;
using ResMapper = Eigen::internal::blas_data_mapper<float, Index, Eigen::ColMajor>;

// The right operands are a few columns: the blocking is sized for this many.
constexpr Index kTypicalColumns = 16;

}  // namespace

void PackedLhs::pack(const ConstMatrixMap& a) {
  if (a.rows() == 0 || a.cols() == 0)
    throw InvalidArgument("PackedLhs::pack: the matrix is " + std::to_string(a.rows()) + " x " +
                          std::to_string(a.cols()) + ", expected a non-empty one");
  rows_ = a.rows();
  depth_ = a.cols();
  // Eigen's cache blocking for this shape, as its own product would choose.
  Index kc = depth_, mc = rows_, nc = kTypicalColumns;
  Eigen::internal::computeProductBlockingSizes<float, float>(kc, mc, nc, Index{1});
  kc_ = kc;
  mc_ = mc;
  blocks_.resize(static_cast<std::size_t>(rows_ * depth_));
  Eigen::internal::gemm_pack_lhs<float, Index, LhsMapper, Traits::mr, Traits::LhsProgress,
                                 Traits::LhsPacket4Packing, Eigen::ColMajor>
      pack_lhs;
  const LhsMapper lhs(a.data(), a.outerStride());
  float* out = blocks_.data();
  for (Index i2 = 0; i2 < rows_; i2 += mc_) {
    const Index m = std::min<Index>(mc_, rows_ - i2);
    for (Index k2 = 0; k2 < depth_; k2 += kc_) {
      const Index k = std::min<Index>(kc_, depth_ - k2);
      pack_lhs(out, lhs.getSubMapper(i2, k2), k, m);
      out += m * k;
    }
  }
}

void PackedLhs::multiply(const ConstRef& b, Matrix& c) const {
  if (!packed()) throw InvalidArgument("PackedLhs::multiply: nothing was packed (call pack first)");
  if (b.rows() != depth_)
    throw InvalidArgument("PackedLhs::multiply: the right operand has " + std::to_string(b.rows()) +
                          " rows, the packed matrix " + std::to_string(depth_) + " columns");
  const Index n = b.cols();
  c.setZero(rows_, n);
  if (n == 0) return;
  rhs_.resize(static_cast<std::size_t>(std::min<Index>(kc_, depth_) * n));
  Eigen::internal::gemm_pack_rhs<float, Index, RhsMapper, Traits::nr, Eigen::ColMajor> pack_rhs;
  Eigen::internal::gebp_kernel<float, float, Index, ResMapper, Traits::mr, Traits::nr, false, false>
      gebp;
  const RhsMapper rhs(b.data(), b.outerStride());
  const ResMapper res(c.data(), c.outerStride());
  const float* block = blocks_.data();
  // Eigen's sequential loop order: row block, depth block; the right operand's depth block is
  // packed again for each row block (there is usually one).
  for (Index i2 = 0; i2 < rows_; i2 += mc_) {
    const Index m = std::min<Index>(mc_, rows_ - i2);
    for (Index k2 = 0; k2 < depth_; k2 += kc_) {
      const Index k = std::min<Index>(kc_, depth_ - k2);
      pack_rhs(rhs_.data(), rhs.getSubMapper(k2, 0), k, n);
      gebp(res.getSubMapper(i2, 0), block, rhs_.data(), m, k, n, 1.0f);
      block += m * k;
    }
  }
}

}  // namespace shoal::nn
