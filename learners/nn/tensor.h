#pragma once
// The data layout of the neural-network core.
//
// Activations are column-major matrices of shape (features x batch): one column per sample, so a
// layer over a batch is one GEMM. Image features are stored HWC inside a column (channel fastest),
// which is the order a convolution's GEMM writes them in.
//
// Parameters of a model live in ONE flat float array, described by a ParamLayout: each tensor is a
// (rows x cols) column-major block at an offset. Layers keep only their offsets and read the array
// passed to each call. This is what lets an optimizer, gradient clipping, a checkpoint or a
// lock-free shared copy (A3C) treat a whole model as one vector, and lets a worker run the same
// layers on its own local copy of the parameters and gradients.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace shoal::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
// Inputs accept a Matrix, a Map or a block of columns/rows without a copy.
using ConstRef = Eigen::Ref<const Matrix>;

// One named tensor in a flat parameter array.
struct TensorInfo {
  std::string name;
  std::int64_t offset = 0;
  std::int64_t rows = 0;
  std::int64_t cols = 0;
  std::int64_t size() const { return rows * cols; }
};

// The list of a model's tensors. Offsets are rounded up to 16 floats (64 bytes) so that every
// tensor starts on a cache line. Names must be unique.
class ParamLayout {
 public:
  // Appends a (rows x cols) tensor and returns its index. Throws InvalidArgument for a duplicate
  // name or a non-positive size.
  std::int64_t add(std::string name, std::int64_t rows, std::int64_t cols);

  // Number of floats a parameter (or gradient) array for this layout holds, padding included.
  std::int64_t size() const { return size_; }
  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  const TensorInfo& tensor(std::int64_t index) const { return tensors_[index]; }
  // The tensor of this name; throws InvalidArgument naming it when absent.
  const TensorInfo& find(const std::string& name) const;
  // Number of real (unpadded) parameters.
  std::int64_t parameter_count() const;

 private:
  std::vector<TensorInfo> tensors_;
  std::int64_t size_ = 0;
};

// A view of tensor `t` inside a parameter (or gradient) array.
inline ConstMatrixMap view(const float* base, const TensorInfo& t) {
  return ConstMatrixMap(base + t.offset, t.rows, t.cols);
}
inline MatrixMap view(float* base, const TensorInfo& t) {
  return MatrixMap(base + t.offset, t.rows, t.cols);
}

// Throws InvalidArgument unless m is (rows x cols); `what` names the argument in the message.
void check_shape(const Matrix& m, std::int64_t rows, std::int64_t cols, const char* what);

}  // namespace shoal::nn
