#pragma once
// Losses over a batch. Each returns the loss and, when the gradient pointer is not null, writes
// the gradient of that returned value with respect to its input.
//
// Weighting: with `weights` empty, the loss is the MEAN over the B samples (columns). With
// weights (one per column), it is the weighted SUM sum_b w_b * l_b, so the caller chooses the
// normalisation (e.g. 1/num_valid for masked, padded steps: a weight of 0 masks a column).

#include <cstdint>
#include <span>

#include "learners/nn/tensor.h"

namespace shoal::nn {

// l_b = -log softmax(logits_b)[label_b]. Throws InvalidArgument for a label outside
// [0, rows) or a label/weight count other than B.
float cross_entropy_with_logits(const ConstRef& logits, std::span<const std::int32_t> labels,
                                std::span<const float> weights, Matrix* dlogits);

// Binary cross-entropy on logits, stable form max(z,0) - z t + log(1 + exp(-|z|)); l_b is the mean
// over the rows of column b. targets has the logits' shape.
float bce_with_logits(const ConstRef& logits, const ConstRef& targets,
                      std::span<const float> weights, Matrix* dlogits);

// l_b = mean over rows of (pred - target)^2. dtarget (when not null) is -dpred, for losses whose
// gradient flows into both sides.
float mean_squared_error(const ConstRef& pred, const ConstRef& target,
                         std::span<const float> weights, Matrix* dpred, Matrix* dtarget);

}  // namespace shoal::nn
