#include "learners/a3c/a3c_loss.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "learners/nn/activations.h"
#include "learners/nn/optimizers.h"

namespace shoal::a3c {

void n_step_returns(std::span<const float> rewards, std::span<const std::uint8_t> dones,
                    std::span<const float> bootstrap, std::int64_t steps, std::int64_t envs,
                    float gamma, std::span<float> returns) {
  const auto n = static_cast<std::size_t>(steps * envs);
  if (rewards.size() != n || dones.size() != n || returns.size() != n ||
      bootstrap.size() != static_cast<std::size_t>(envs))
    throw InvalidArgument("n_step_returns: for " + std::to_string(steps) + " steps x " +
                          std::to_string(envs) + " envs expected " + std::to_string(n) +
                          " rewards/dones/returns and " + std::to_string(envs) +
                          " bootstrap values; got " + std::to_string(rewards.size()) + "/" +
                          std::to_string(dones.size()) + "/" + std::to_string(returns.size()) +
                          " and " + std::to_string(bootstrap.size()));
  for (std::int64_t b = 0; b < envs; ++b) {
    float r = bootstrap[b];
    for (std::int64_t t = steps; t-- > 0;) {
      const std::size_t i = static_cast<std::size_t>(t * envs + b);
      r = rewards[i] + (dones[i] ? 0.0f : gamma * r);
      returns[i] = r;
    }
  }
}

void a3c_step_loss(const nn::Matrix& log_probs, const nn::Matrix& value,
                   std::span<const std::int32_t> actions, std::span<const float> returns,
                   std::int64_t count, float value_coef, float entropy_coef, A3cLossParts& parts,
                   nn::Matrix& dlogits, nn::Matrix& dvalue, nn::Matrix& scratch) {
  const std::int64_t a_count = log_probs.rows(), b_count = log_probs.cols();
  if (value.rows() != 1 || value.cols() != b_count ||
      static_cast<std::int64_t>(actions.size()) != b_count ||
      static_cast<std::int64_t>(returns.size()) != b_count || count <= 0)
    throw InvalidArgument("a3c_step_loss: " + std::to_string(b_count) + " columns of log-probs, " +
                          std::to_string(value.cols()) + " values, " +
                          std::to_string(actions.size()) + " actions, " +
                          std::to_string(returns.size()) + " returns (count " +
                          std::to_string(count) + "); they must match");
  const float inv_n = 1.0f / static_cast<float>(count);
  scratch.resize(a_count, b_count);  // d L / d log_probs
  dvalue.resize(1, b_count);
  for (std::int64_t b = 0; b < b_count; ++b) {
    const std::int32_t a = actions[b];
    if (a < 0 || a >= a_count)
      throw InvalidArgument("a3c_step_loss: action " + std::to_string(a) + " outside [0, " +
                            std::to_string(a_count) + ")");
    const float v = value(0, b);
    const float adv = returns[b] - v;
    double h = 0;
    for (std::int64_t j = 0; j < a_count; ++j) {
      const float lp = log_probs(j, b);
      const float p = std::exp(lp);
      h -= static_cast<double>(p) * lp;
      // -entropy_coef * H with dH/dlp_j = -p_j (lp_j + 1).
      scratch(j, b) = entropy_coef * inv_n * p * (lp + 1.0f);
    }
    scratch(a, b) -= adv * inv_n;
    parts.policy -= static_cast<double>(log_probs(a, b)) * adv * inv_n;
    parts.value += 0.5 * static_cast<double>(v - returns[b]) * (v - returns[b]) * inv_n;
    parts.entropy += h * inv_n;
    dvalue(0, b) = value_coef * inv_n * (v - returns[b]);
  }
  nn::log_softmax_backward(log_probs, scratch, dlogits);
}

namespace {

// Multiplies by `scale` and returns the global norm of the result, in one pass. The squares are
// summed in double in 8 interleaved partial sums (one vector register) that are added at the
// end: a single running sum is one long chain of dependent additions, and it took 5.6% of a
// symbolic run (docs/a3c.md, "Throughput of the small networks").
float scale_and_norm(std::span<float> g, float scale) {
  constexpr std::size_t kLanes = 8;
  double part[kLanes] = {};
  const std::size_t whole = g.size() / kLanes * kLanes;
  for (std::size_t i = 0; i < whole; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) {
      const float v = g[i + l] * scale;
      g[i + l] = v;
      part[l] += static_cast<double>(v) * v;
    }
  for (std::size_t i = whole; i < g.size(); ++i) {
    const float v = g[i] * scale;
    g[i] = v;
    part[i - whole] += static_cast<double>(v) * v;
  }
  double sum = 0;
  for (double p : part) sum += p;
  return static_cast<float>(std::sqrt(sum));
}

// Scales g to norm max_norm when its norm exceeds it (clip_global_norm's rule).
float clip_to(std::span<float> g, float norm, float max_norm) {
  if (norm > max_norm && norm > 0) {
    const float factor = max_norm / norm;
    for (float& v : g) v *= factor;
  }
  return norm;
}

}  // namespace

GradNorms scale_and_clip(std::span<float> grads, std::size_t policy_size, float scale,
                         float max_norm, Clip mode) {
  if (policy_size > grads.size())
    throw InvalidArgument("scale_and_clip: policy size " + std::to_string(policy_size) +
                          " exceeds the " + std::to_string(grads.size()) + " gradients");
  GradNorms n;
  if (mode == Clip::Joint) {
    n.policy = clip_to(grads, scale_and_norm(grads, scale), max_norm);
  } else {
    const auto policy = grads.first(policy_size), icm = grads.subspan(policy_size);
    n.policy = clip_to(policy, scale_and_norm(policy, scale), max_norm);
    n.icm = clip_to(icm, scale_and_norm(icm, scale), max_norm);
  }
  return n;
}

}  // namespace shoal::a3c
