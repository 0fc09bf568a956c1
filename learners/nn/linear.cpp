#include "learners/nn/linear.h"

#include "learners/nn/init.h"

namespace shoal::nn {

Linear::Linear(ParamLayout& layout, const std::string& name, std::int64_t in, std::int64_t out)
    : in_(in), out_(out) {
  w_index_ = static_cast<std::uint32_t>(layout.add(name + ".w", out, in));
  w_ = layout.tensor(w_index_);
  b_ = layout.tensor(layout.add(name + ".b", out, 1));
}

void Linear::forward(const float* params, const ConstRef& x, Matrix& y) const {
  y.resize(out_, x.cols());
  y.noalias() = view(params, w_) * x;
  y.colwise() += view(params, b_).col(0);
}

void Linear::backward(const float* params, const ConstRef& x, const ConstRef& dy, float* grads,
                      Matrix* dx) const {
  view(grads, w_).noalias() += dy * x.transpose();
  view(grads, b_).col(0) += dy.rowwise().sum();
  if (dx != nullptr) {
    dx->resize(in_, dy.cols());
    dx->noalias() = view(params, w_).transpose() * dy;
  }
}

void Linear::init_normc(std::span<float> params, float std, std::uint64_t seed) const {
  nn::init_normc(params, w_, std, seed, w_index_);
  init_zeros(params, b_);
}

void Linear::init_glorot(std::span<float> params, std::uint64_t seed) const {
  init_glorot_uniform(params, w_, in_, out_, seed, w_index_);
  init_zeros(params, b_);
}

}  // namespace shoal::nn
