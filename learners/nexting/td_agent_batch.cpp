#include "learners/nexting/td_agent_batch.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace shoal {
namespace {

void check_length(const char* what, std::size_t got, int64_t want) {
  if (static_cast<int64_t>(got) != want)
    throw InvalidArgument(std::string("TdAgentBatch::update: ") + what + " has length " +
                          std::to_string(got) + ", expected " + std::to_string(want));
}

}  // namespace

TdAgentBatch::TdAgentBatch(TdConfig config, int64_t num_agents)
    : config_(std::move(config)), num_agents_(num_agents), checker_(1) {
  validate(config_);
  if (num_agents < 1)
    throw ConfigError("TdAgentBatch: num_agents = " + std::to_string(num_agents) + " must be >= 1");
  row_ = config_.num_predictions() * config_.num_features;
  theta_ = AlignedBuffer<float>(num_agents_ * row_);
  trace_ = AlignedBuffer<float>(num_agents_ * row_);
  checker_ = FeatureChecker(config_.num_features);
}

std::span<float> TdAgentBatch::weights(int64_t agent) {
  return {theta_.data() + agent * row_, static_cast<std::size_t>(row_)};
}
std::span<const float> TdAgentBatch::weights(int64_t agent) const {
  return {theta_.data() + agent * row_, static_cast<std::size_t>(row_)};
}
std::span<const float> TdAgentBatch::traces(int64_t agent) const {
  return {trace_.data() + agent * row_, static_cast<std::size_t>(row_)};
}

float TdAgentBatch::predict(int64_t agent, int64_t p, const int32_t* active) const {
  return active_sum(theta_.data() + agent * row_ + p * config_.num_features, active,
                    config_.num_active);
}

void TdAgentBatch::clear_traces() { std::fill(trace_.data(), trace_.data() + trace_.size(), 0.f); }

void TdAgentBatch::update(std::span<const int32_t> active, std::span<const float> cumulant,
                          std::span<const int32_t> next_active, std::span<const TdTransition> kind,
                          const ParallelConfig& parallel) {
  // Validate the whole call before touching any weight.
  const int64_t m = config_.num_active, P = num_predictions(), n = num_features();
  check_length("active", active.size(), num_agents_ * m);
  check_length("next_active", next_active.size(), num_agents_ * m);
  check_length("kind", kind.size(), num_agents_);
  const bool shared_cumulant = static_cast<int64_t>(cumulant.size()) == num_agents_;
  if (!shared_cumulant) check_length("cumulant (A or A x P)", cumulant.size(), num_agents_ * P);
  checker_.check("TdAgentBatch::update active", active, config_.num_active);
  checker_.check("TdAgentBatch::update next_active", next_active, config_.num_active);

  // Agents are independent: each chunk updates whole agents with its own thread's feature row.
  const TdLambdaParams params = config_.params();
  const float* gamma = config_.gammas.data();
  parallel_for(num_agents_, parallel, [&](int64_t begin, int64_t end) {
    float* phi = thread_feature_row(n);
    for (int64_t i = begin; i < end; ++i) {
      if (kind[i] == TdTransition::Skip) continue;
      TdTransitionView t;
      t.active = active.data() + i * m;
      t.next_active = next_active.data() + i * m;
      t.num_active = static_cast<int32_t>(m);
      t.cumulant = cumulant.data() + (shared_cumulant ? i : i * P);
      t.cumulant_stride = shared_cumulant ? 0 : 1;
      t.kind = kind[i];
      scatter_features(phi, t.active, t.num_active, 1.0f);
      td_lambda_rows(theta_.data() + i * row_, trace_.data() + i * row_, n, gamma, 0, P, phi, t,
                     params);
      scatter_features(phi, t.active, t.num_active, 0.0f);
    }
  });
}

}  // namespace shoal
