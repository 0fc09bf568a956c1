#include "learners/nn/optimizers.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/error.h"

namespace shoal::nn {
namespace {

void check_size(std::int64_t expected, std::size_t got, const char* what) {
  if (static_cast<std::int64_t>(got) != expected) {
    throw InvalidArgument(std::string(what) + " has " + std::to_string(got) +
                          " values, the optimizer was made for " + std::to_string(expected));
  }
}

float load_relaxed(const float* p) {
  return std::atomic_ref<float>(*const_cast<float*>(p)).load(std::memory_order_relaxed);
}

void store_relaxed(float* p, float value) {
  std::atomic_ref<float>(*p).store(value, std::memory_order_relaxed);
}

// Asks for the cache lines of the shared parameters [begin, end) in the exclusive state. With
// several workers the lines were last written by another core, and the element-by-element
// update stalled on each of them in turn (74% of Adam's samples in a 2-worker run on the load of
// the shared parameter): requested one block ahead, they arrive while the block before is
// computed.
void prefetch_for_write(const float* begin, const float* end) {
  constexpr std::ptrdiff_t kLine = 64 / sizeof(float);
  for (const float* p = begin; p < end; p += kLine) __builtin_prefetch(p, 1, 3);
}

}  // namespace

float global_norm(std::span<const float> grads) {
  double sum = 0;
  for (float g : grads) sum += static_cast<double>(g) * g;
  return static_cast<float>(std::sqrt(sum));
}

float clip_global_norm(std::span<float> grads, float max_norm) {
  const float norm = global_norm(grads);
  if (norm > max_norm && norm > 0) {
    const float scale = max_norm / norm;
    for (float& g : grads) g *= scale;
  }
  return norm;
}

Adam::Adam(std::int64_t size, AdamConfig config)
    : config_(config),
      m_(static_cast<std::size_t>(size), 0.0f),
      v_(static_cast<std::size_t>(size), 0.0f) {}

float Adam::step_size() {
  ++t_;
  const double t = static_cast<double>(t_);
  return static_cast<float>(config_.lr * std::sqrt(1.0 - std::pow(config_.beta2, t)) /
                            (1.0 - std::pow(config_.beta1, t)));
}

void Adam::step(std::span<float> params, std::span<const float> grads) {
  check_size(static_cast<std::int64_t>(m_.size()), params.size(), "Adam params");
  check_size(static_cast<std::int64_t>(m_.size()), grads.size(), "Adam grads");
  const float lr_t = step_size();
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  for (std::size_t i = 0; i < params.size(); ++i) {
    m_[i] = b1 * m_[i] + (1.0f - b1) * grads[i];
    v_[i] = b2 * v_[i] + (1.0f - b2) * grads[i] * grads[i];
    params[i] -= lr_t * m_[i] / (std::sqrt(v_[i]) + eps);
  }
}

void Adam::step_shared(float* shared_params, std::span<const float> grads) {
  check_size(static_cast<std::int64_t>(m_.size()), grads.size(), "Adam grads");
  const float lr_t = step_size();
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  // The moments and the step of a block first, in a loop of plain floats that the compiler
  // vectorizes (sqrt and division are exact in SIMD too, and contraction is off: the same bits as
  // one element at a time); then the atomic read-modify-write of the shared parameters, which
  // cannot be vectorized, is a load, a subtraction and a store per element.
  constexpr std::size_t kBlock = 256;
  alignas(64) float step[kBlock];
  const std::size_t n = grads.size();
  for (std::size_t i0 = 0; i0 < n; i0 += kBlock) {
    const std::size_t len = std::min(kBlock, n - i0);
    prefetch_for_write(shared_params + std::min(i0 + kBlock, n),
                       shared_params + std::min(i0 + 2 * kBlock, n));
    float* m = m_.data() + i0;
    float* v = v_.data() + i0;
    const float* g = grads.data() + i0;
    for (std::size_t k = 0; k < len; ++k) {
      m[k] = b1 * m[k] + (1.0f - b1) * g[k];
      v[k] = b2 * v[k] + (1.0f - b2) * g[k] * g[k];
      step[k] = lr_t * m[k] / (std::sqrt(v[k]) + eps);
    }
    float* p = shared_params + i0;
    for (std::size_t k = 0; k < len; ++k) store_relaxed(p + k, load_relaxed(p + k) - step[k]);
  }
}

RmsProp::RmsProp(std::int64_t size, RmsPropConfig config)
    : config_(config), ms_(static_cast<std::size_t>(size), 0.0f) {}

void RmsProp::step(std::span<float> params, std::span<const float> grads) {
  check_size(static_cast<std::int64_t>(ms_.size()), params.size(), "RMSProp params");
  check_size(static_cast<std::int64_t>(ms_.size()), grads.size(), "RMSProp grads");
  const float d = config_.decay;
  for (std::size_t i = 0; i < params.size(); ++i) {
    ms_[i] = d * ms_[i] + (1.0f - d) * grads[i] * grads[i];
    params[i] -= config_.lr * grads[i] / std::sqrt(ms_[i] + config_.eps);
  }
}

void RmsProp::step_shared(float* shared_params, std::span<const float> grads) {
  check_size(static_cast<std::int64_t>(ms_.size()), grads.size(), "RMSProp grads");
  const float d = config_.decay;
  for (std::size_t i = 0; i < grads.size(); ++i) {
    ms_[i] = d * ms_[i] + (1.0f - d) * grads[i] * grads[i];
    const float p = load_relaxed(shared_params + i);
    store_relaxed(shared_params + i, p - config_.lr * grads[i] / std::sqrt(ms_[i] + config_.eps));
  }
}

void load_shared(const float* shared_params, std::span<float> local) {
  for (std::size_t i = 0; i < local.size(); ++i) local[i] = load_relaxed(shared_params + i);
}

}  // namespace shoal::nn
