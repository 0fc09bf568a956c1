#pragma once
// Optimizers and gradient clipping over a model's flat parameter array (see tensor.h).

#include <cstdint>
#include <span>
#include <vector>

namespace shoal::nn {

// Euclidean norm of a whole gradient array (accumulated in double).
float global_norm(std::span<const float> grads);
// Scales grads so that their global norm is at most max_norm; returns the norm before clipping.
float clip_global_norm(std::span<float> grads, float max_norm);

struct AdamConfig {
  float lr = 1e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
};

// Adam in TensorFlow's form: lr_t = lr * sqrt(1 - beta2^t) / (1 - beta1^t),
// p -= lr_t * m / (sqrt(v) + eps). The moment arrays are this object's own state.
class Adam {
 public:
  Adam(std::int64_t size, AdamConfig config);
  // One update of `params` from `grads`; both have the optimizer's size (InvalidArgument if not).
  void step(std::span<float> params, std::span<const float> grads);
  // The same update applied to parameters that other threads read and update concurrently
  // (Hogwild): every element is loaded and stored through std::atomic_ref with relaxed order, so
  // concurrent updates may interleave but are never a data race. Only this call's own moments
  // are touched, so each thread needs its own Adam.
  void step_shared(float* shared_params, std::span<const float> grads);

  std::int64_t steps() const { return t_; }
  std::span<float> first_moment() { return m_; }
  std::span<float> second_moment() { return v_; }
  std::span<const float> first_moment() const { return m_; }
  std::span<const float> second_moment() const { return v_; }
  // Restores the step count (with the moments, through the spans above) when resuming.
  void set_steps(std::int64_t t) { t_ = t; }
  const AdamConfig& config() const { return config_; }
  // The learning rate of the next steps (a schedule's).
  void set_lr(float lr) { config_.lr = lr; }

 private:
  float step_size();
  AdamConfig config_;
  std::int64_t t_ = 0;
  std::vector<float> m_, v_;
};

struct RmsPropConfig {
  float lr = 7e-4f;
  float decay = 0.99f;
  float eps = 0.1f;
};

// RMSProp (as in the A3C paper): ms = decay * ms + (1 - decay) g^2, p -= lr g / sqrt(ms + eps).
class RmsProp {
 public:
  RmsProp(std::int64_t size, RmsPropConfig config);
  void step(std::span<float> params, std::span<const float> grads);
  void step_shared(float* shared_params, std::span<const float> grads);
  std::span<float> mean_square() { return ms_; }

 private:
  RmsPropConfig config_;
  std::vector<float> ms_;
};

// Copies shared parameters (being updated by other threads) into a local array with relaxed
// atomic loads: the local copy may mix old and new values, never a torn float.
void load_shared(const float* shared_params, std::span<float> local);

}  // namespace shoal::nn
