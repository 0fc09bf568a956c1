#include "learners/nexting/td_reference.h"

namespace shoal::testing {

ReferenceTd::ReferenceTd(int64_t num_features, std::vector<float> gammas, float lam, float step,
                         TraceKind kind)
    : n(num_features), gamma(std::move(gammas)), lambda(lam), alpha(step), trace_kind(kind) {
  theta.assign(gamma.size() * n, 0.0f);
  trace.assign(gamma.size() * n, 0.0f);
}

void ReferenceTd::update(const std::vector<int32_t>& active, const std::vector<float>& cumulant,
                         const std::vector<int32_t>& next_active, TdTransition kind) {
  if (kind == TdTransition::Skip) return;
  for (std::size_t p = 0; p < gamma.size(); ++p) {
    float* w = theta.data() + p * n;
    float* e = trace.data() + p * n;
    // v = phi . theta, v' = phi' . theta (none past a terminal)
    float v = 0.0f;
    for (int32_t a : active) v += w[a];
    float v_next = 0.0f;
    if (kind != TdTransition::Terminal)
      for (int32_t a : next_active) v_next += w[a];
    const float delta = cumulant[p] + gamma[p] * v_next - v;
    // e <- gamma lambda e, then + phi (or = 1 where phi is 1)
    for (int64_t j = 0; j < n; ++j) e[j] = gamma[p] * lambda * e[j];
    for (int32_t a : active) e[a] = trace_kind == TraceKind::Accumulating ? e[a] + 1.0f : 1.0f;
    // theta <- theta + alpha delta e
    for (int64_t j = 0; j < n; ++j) w[j] = w[j] + alpha * delta * e[j];
    if (kind != TdTransition::Continue)
      for (int64_t j = 0; j < n; ++j) e[j] = 0.0f;
  }
}

}  // namespace shoal::testing
