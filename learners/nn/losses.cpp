#include "learners/nn/losses.h"

#include <cmath>

#include "core/error.h"
#include "learners/nn/activations.h"

namespace shoal::nn {
namespace {

// The weight of column b: 1/B for a mean, or the caller's weight.
void check_weights(std::span<const float> weights, std::int64_t batch, const char* loss) {
  if (!weights.empty() && static_cast<std::int64_t>(weights.size()) != batch) {
    throw InvalidArgument(std::string(loss) + ": " + std::to_string(weights.size()) +
                          " weights for a batch of " + std::to_string(batch));
  }
}

float column_weight(std::span<const float> weights, std::int64_t b, std::int64_t batch) {
  return weights.empty() ? 1.0f / static_cast<float>(batch) : weights[b];
}

void check_same_shape(const ConstRef& a, const ConstRef& b, const char* loss) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw InvalidArgument(std::string(loss) + ": prediction is " + std::to_string(a.rows()) +
                          " x " + std::to_string(a.cols()) + ", target is " +
                          std::to_string(b.rows()) + " x " + std::to_string(b.cols()));
  }
}

// The start the elementwise losses (bce, mse) share: the shapes and weights checked, the
// gradient sized. Returns 1 / rows, each element's share of its column's weight.
float start_elementwise_loss(const ConstRef& pred, const ConstRef& target,
                             std::span<const float> weights, Matrix* grad, const char* loss) {
  check_same_shape(pred, target, loss);
  check_weights(weights, pred.cols(), loss);
  if (grad != nullptr) grad->resize(pred.rows(), pred.cols());
  return 1.0f / static_cast<float>(pred.rows());
}

}  // namespace

float cross_entropy_with_logits(const ConstRef& logits, std::span<const std::int32_t> labels,
                                std::span<const float> weights, Matrix* dlogits) {
  const std::int64_t batch = logits.cols();
  if (static_cast<std::int64_t>(labels.size()) != batch) {
    throw InvalidArgument("cross_entropy: " + std::to_string(labels.size()) +
                          " labels for a batch of " + std::to_string(batch));
  }
  check_weights(weights, batch, "cross_entropy");
  for (std::int64_t b = 0; b < batch; ++b) {
    if (labels[b] < 0 || labels[b] >= logits.rows()) {
      throw InvalidArgument("cross_entropy: label " + std::to_string(labels[b]) + " at column " +
                            std::to_string(b) + ", expected 0.." +
                            std::to_string(logits.rows() - 1));
    }
  }
  Matrix log_probs;
  log_softmax(logits, log_probs);
  double loss = 0;
  if (dlogits != nullptr) dlogits->resize(logits.rows(), batch);
  for (std::int64_t b = 0; b < batch; ++b) {
    const float w = column_weight(weights, b, batch);
    loss -= static_cast<double>(w) * log_probs(labels[b], b);
    if (dlogits != nullptr) {
      // d(-log p_y)/dz = softmax(z) - onehot(y).
      dlogits->col(b) = log_probs.col(b).array().exp() * w;
      (*dlogits)(labels[b], b) -= w;
    }
  }
  return static_cast<float>(loss);
}

float bce_with_logits(const ConstRef& logits, const ConstRef& targets,
                      std::span<const float> weights, Matrix* dlogits) {
  const float per_row = start_elementwise_loss(logits, targets, weights, dlogits, "bce");
  const std::int64_t batch = logits.cols();
  double loss = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    const float w = column_weight(weights, b, batch) * per_row;
    for (std::int64_t i = 0; i < logits.rows(); ++i) {
      const float z = logits(i, b);
      const float t = targets(i, b);
      loss +=
          static_cast<double>(w) * (std::max(z, 0.0f) - z * t + std::log1p(std::exp(-std::abs(z))));
      if (dlogits != nullptr) (*dlogits)(i, b) = w * (1.0f / (1.0f + std::exp(-z)) - t);
    }
  }
  return static_cast<float>(loss);
}

float mean_squared_error(const ConstRef& pred, const ConstRef& target,
                         std::span<const float> weights, Matrix* dpred, Matrix* dtarget) {
  const float per_row = start_elementwise_loss(pred, target, weights, dpred, "mse");
  const std::int64_t batch = pred.cols();
  double loss = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    const float w = column_weight(weights, b, batch) * per_row;
    const auto diff = (pred.col(b) - target.col(b)).eval();
    loss += static_cast<double>(w) * diff.squaredNorm();
    if (dpred != nullptr) dpred->col(b) = diff * (2.0f * w);
  }
  if (dtarget != nullptr) {
    if (dpred != nullptr) {
      *dtarget = -*dpred;
    } else {
      Matrix d;
      mean_squared_error(pred, target, weights, &d, nullptr);
      *dtarget = -d;
    }
  }
  return static_cast<float>(loss);
}

}  // namespace shoal::nn
