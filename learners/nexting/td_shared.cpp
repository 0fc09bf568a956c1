#include "learners/nexting/td_shared.h"

#include <algorithm>
#include <string>

#include "core/error.h"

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
  // Group predictions by discount: one trace row per distinct gamma.
  for (float g : config_.gammas) {
    const auto it = std::find(group_gamma_.begin(), group_gamma_.end(), g);
    group_.push_back(static_cast<int32_t>(it - group_gamma_.begin()));
    if (it == group_gamma_.end()) group_gamma_.push_back(g);
  }
  num_groups_ = static_cast<int64_t>(group_gamma_.size());
  theta_ = AlignedBuffer<float>(config_.num_predictions() * config_.num_features);
  trace_ = AlignedBuffer<float>(num_streams_ * num_groups_ * config_.num_features);
  checker_ = FeatureChecker(config_.num_features);
}

std::span<const float> TdShared::trace(int64_t stream, int64_t p) const {
  const int64_t n = num_features();
  return {trace_.data() + (stream * num_groups_ + group_[p]) * n, static_cast<std::size_t>(n)};
}

float TdShared::predict(int64_t p, const int32_t* active) const {
  return active_sum(theta_.data() + p * num_features(), active, config_.num_active);
}

double TdShared::bytes_per_update() const {
  return static_cast<double>(num_predictions() + num_streams_ * num_groups_) *
         static_cast<double>(num_features()) * 8.0;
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

  // Stream by stream: the shared trace rows first (parallel over groups; few and short), then
  // every prediction's weights along its row (parallel over predictions), then the traces of an
  // ended episode are cleared. Each prediction sees the streams in order, whatever the split.
  const TdLambdaParams params = config_.params();
  const float* gamma = config_.gammas.data();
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
    float* traces = trace_.data() + s * num_groups_ * n;
    scatter_features(phi, t.active, t.num_active, 1.0f);
    parallel_for(num_groups_, {std::min<int>(parallel.threads, static_cast<int>(num_groups_)), 0},
                 [&](int64_t begin, int64_t end) {
                   for (int64_t g = begin; g < end; ++g)
                     td_trace_row(traces + g * n, n, phi, group_gamma_[g] * params.lambda,
                                  params.trace);
                 });
    scatter_features(phi, t.active, t.num_active, 0.0f);
    parallel_for(P, parallel, [&](int64_t begin, int64_t end) {
      td_weight_rows(theta_.data(), traces, group_.data(), n, gamma, begin, end, t, params.alpha);
    });
    if (t.kind != TdTransition::Continue) std::fill(traces, traces + num_groups_ * n, 0.0f);
  }
}

}  // namespace shoal
