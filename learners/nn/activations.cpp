#include "learners/nn/activations.h"

#include "core/error.h"

namespace shoal::nn {

void activate(Activation f, Matrix& x) {
  switch (f) {
    case Activation::Identity:
      return;
    case Activation::Relu:
      x = x.cwiseMax(0.0f);
      return;
    case Activation::Elu:
      // max(x, 0) + (exp(min(x, 0)) - 1): x for x > 0 (the second term is exactly 0), exp(x) - 1
      // otherwise. Written without select(), which Eigen does not vectorise (it would call libm's
      // scalar expf per element), so exp runs on whole SIMD registers.
      x = x.array().max(0.0f) + (x.array().min(0.0f).exp() - 1.0f);
      return;
    case Activation::Tanh:
      x = x.array().tanh();
      return;
    case Activation::Sigmoid:
      x = 1.0f / (1.0f + (-x.array()).exp());
      return;
  }
}

void activation_backward(Activation f, const ConstRef& y, Matrix& dy) {
  if (y.rows() != dy.rows() || y.cols() != dy.cols()) {
    throw InvalidArgument("activation backward: y is " + std::to_string(y.rows()) + " x " +
                          std::to_string(y.cols()) + ", dy is " + std::to_string(dy.rows()) +
                          " x " + std::to_string(dy.cols()));
  }
  switch (f) {
    case Activation::Identity:
      return;
    case Activation::Relu:
      dy = (y.array() > 0.0f).select(dy.array(), 0.0f);
      return;
    case Activation::Elu:
      // For x <= 0, y = exp(x) - 1 in (-1, 0], so f'(x) = y + 1 <= 1; for x > 0, f'(x) = 1 and
      // y + 1 > 1. So f'(x) = min(y + 1, 1), without a select (see activate).
      dy = dy.array() * (y.array() + 1.0f).min(1.0f);
      return;
    case Activation::Tanh:
      dy = dy.array() * (1.0f - y.array().square());
      return;
    case Activation::Sigmoid:
      dy = dy.array() * y.array() * (1.0f - y.array());
      return;
  }
}

void log_softmax(const ConstRef& logits, Matrix& log_probs) {
  log_probs.resize(logits.rows(), logits.cols());
  for (std::int64_t j = 0; j < logits.cols(); ++j) {
    // Shift by the max first: (z - m) is exact enough that large logits keep their precision.
    const float m = logits.col(j).maxCoeff();
    log_probs.col(j) = logits.col(j).array() - m;
    log_probs.col(j).array() -= std::log(log_probs.col(j).array().exp().sum());
  }
}

void softmax(const ConstRef& logits, Matrix& probs) {
  probs.resize(logits.rows(), logits.cols());
  for (std::int64_t j = 0; j < logits.cols(); ++j) {
    probs.col(j) = (logits.col(j).array() - logits.col(j).maxCoeff()).exp();
    probs.col(j) /= probs.col(j).sum();
  }
}

void log_softmax_backward(const ConstRef& log_probs, const ConstRef& dlog_probs, Matrix& dlogits) {
  dlogits.resize(log_probs.rows(), log_probs.cols());
  for (std::int64_t j = 0; j < log_probs.cols(); ++j) {
    const float total = dlog_probs.col(j).sum();
    dlogits.col(j) = dlog_probs.col(j).array() - log_probs.col(j).array().exp() * total;
  }
}

}  // namespace shoal::nn
