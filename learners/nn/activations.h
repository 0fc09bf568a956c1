#pragma once
// Element-wise activations and the softmax family, over (features x batch) matrices. Backward
// passes use the forward OUTPUT y, which every activation here can be differentiated from.

#include "learners/nn/tensor.h"

namespace shoal::nn {

enum class Activation { Identity, Relu, Elu, Tanh, Sigmoid };

// x <- f(x).
void activate(Activation f, Matrix& x);
// dy <- dy * f'(x), with f' written in terms of y = f(x).
void activation_backward(Activation f, const ConstRef& y, Matrix& dy);

// Column-wise softmax and log-softmax (max-shifted, so large logits do not overflow).
void softmax(const ConstRef& logits, Matrix& probs);
void log_softmax(const ConstRef& logits, Matrix& log_probs);
// dlogits = dlog_probs - softmax * column sums of dlog_probs.
void log_softmax_backward(const ConstRef& log_probs, const ConstRef& dlog_probs, Matrix& dlogits);

}  // namespace shoal::nn
