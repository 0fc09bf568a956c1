#include "learners/nexting/td_shared.h"

#include <string>

#include "kernels/error.h"

namespace shoal {
namespace {

void check_length(const char* what, std::size_t got, int64_t want) {
  if (static_cast<int64_t>(got) != want)
    throw InvalidArgument(std::string("TdShared::update: ") + what + " has length " +
                          std::to_string(got) + ", expected " + std::to_string(want));
}

}  // namespace

TdShared::TdShared(TdConfig config, int64_t num_streams)
    : config_(std::move(config)), num_streams_(num_streams), checker_(1) {
  validate(config_);
  if (num_streams < 1)
    throw ConfigError("TdShared: num_streams = " + std::to_string(num_streams) + " must be >= 1");
  const int64_t row = config_.num_predictions() * config_.num_features;
  theta_ = AlignedBuffer<float>(row);
  trace_ = AlignedBuffer<float>(num_streams_ * row);
  checker_ = FeatureChecker(config_.num_features);
}

std::span<const float> TdShared::traces(int64_t stream) const {
  const int64_t row = num_predictions() * num_features();
  return {trace_.data() + stream * row, static_cast<std::size_t>(row)};
}

float TdShared::predict(int64_t p, const int32_t* active) const {
  return active_sum(theta_.data() + p * num_features(), active, config_.num_active);
}

double TdShared::bytes_per_update() const {
  return static_cast<double>(num_predictions()) * static_cast<double>(num_features()) * 4.0 *
         (2.0 + 2.0 * static_cast<double>(num_streams_));
}

void TdShared::update(std::span<const int32_t> active, std::span<const float> cumulant,
                      std::span<const int32_t> next_active, std::span<const TdTransition> kind,
                      const ParallelConfig& parallel) {
  // Validate the whole call before touching any weight.
  const int64_t m = config_.num_active, P = num_predictions(), n = num_features();
  check_length("active", active.size(), num_streams_ * m);
  check_length("next_active", next_active.size(), num_streams_ * m);
  check_length("kind", kind.size(), num_streams_);
  check_length("cumulant", cumulant.size(), num_streams_ * P);
  checker_.check("TdShared::update active", active, config_.num_active);
  checker_.check("TdShared::update next_active", next_active, config_.num_active);

  // Chunks of predictions; within a chunk the streams go in order, so each prediction sees the
  // same sequence of updates whatever the split.
  const TdLambdaParams params = config_.params();
  const float* gamma = config_.gammas.data();
  parallel_for(P, parallel, [&](int64_t begin, int64_t end) {
    float* phi = thread_feature_row(n);
    for (int64_t s = 0; s < num_streams_; ++s) {
      if (kind[s] == TdTransition::Skip) continue;
      TdTransitionView t;
      t.active = active.data() + s * m;
      t.next_active = next_active.data() + s * m;
      t.num_active = static_cast<int32_t>(m);
      t.cumulant = cumulant.data() + s * P;
      t.cumulant_stride = 1;
      t.kind = kind[s];
      scatter_features(phi, t.active, t.num_active, 1.0f);
      td_lambda_rows(theta_.data(), trace_.data() + s * P * n, n, gamma, begin, end, phi, t,
                     params);
      scatter_features(phi, t.active, t.num_active, 0.0f);
    }
  });
}

}  // namespace shoal
