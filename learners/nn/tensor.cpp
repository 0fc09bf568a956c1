#include "learners/nn/tensor.h"

#include "core/error.h"

namespace shoal::nn {

std::int64_t ParamLayout::add(std::string name, std::int64_t rows, std::int64_t cols) {
  if (rows <= 0 || cols <= 0) {
    throw InvalidArgument("parameter tensor '" + name + "' has shape " + std::to_string(rows) +
                          " x " + std::to_string(cols) + ", expected positive sizes");
  }
  for (const TensorInfo& t : tensors_) {
    if (t.name == name) throw InvalidArgument("parameter tensor '" + name + "' added twice");
  }
  // Cache-line alignment of every tensor start.
  constexpr std::int64_t kAlign = 16;
  TensorInfo t{std::move(name), size_, rows, cols};
  size_ += (t.size() + kAlign - 1) / kAlign * kAlign;
  tensors_.push_back(std::move(t));
  return static_cast<std::int64_t>(tensors_.size()) - 1;
}

const TensorInfo& ParamLayout::find(const std::string& name) const {
  for (const TensorInfo& t : tensors_) {
    if (t.name == name) return t;
  }
  throw InvalidArgument("no parameter tensor named '" + name + "'");
}

std::int64_t ParamLayout::parameter_count() const {
  std::int64_t n = 0;
  for (const TensorInfo& t : tensors_) n += t.size();
  return n;
}

void check_shape(const Matrix& m, std::int64_t rows, std::int64_t cols, const char* what) {
  if (m.rows() != rows || m.cols() != cols) {
    throw InvalidArgument(std::string(what) + " has shape " + std::to_string(m.rows()) + " x " +
                          std::to_string(m.cols()) + ", expected " + std::to_string(rows) + " x " +
                          std::to_string(cols));
  }
}

}  // namespace shoal::nn
