#pragma once
// TD(lambda) update of linear predictions over binary features, on raw rows of weights and
// traces. Stateless: the caller owns the memory and picks the rows.
//
// Each prediction p has weights theta_p and a trace e_p (rows of n floats), a discount gamma_p
// and a cumulant c_p. With phi, phi' the feature vectors of a transition:
//   v = phi . theta_p,  v' = phi' . theta_p (0 when the next state is terminal)
//   delta = c_p + gamma_p v' - v
//   e_p <- gamma_p lambda e_p + phi         (accumulating)  or  phi_j ? 1 : gamma_p lambda e_pj
//   theta_p <- theta_p + alpha delta e_p
// and after the last transition of an episode, e_p <- 0.
//
// The numerical recipe is fixed so that a plain scalar loop reproduces it bit for bit: the dot
// products sum in active-list order, and the trace/weight pass is one multiply-add per element
// evaluated as separate float operations (the learners are compiled with -ffp-contract=off).

#include <cstdint>

namespace shoal {

enum class TraceKind : uint8_t { Accumulating, Replacing };

// How a transition relates to the episode around it.
enum class TdTransition : uint8_t {
  Continue = 0,   // a step inside an episode: bootstrap from the next features
  Terminal = 1,   // the step that ends an episode naturally: no bootstrap, traces cleared after
  Truncated = 2,  // a time-limit end: bootstrap (the state is not terminal), traces cleared after
  Skip = 3,       // no transition (e.g. the reset step of NextStep autoreset): nothing changes
};

// Step-size, trace decay and trace kind shared by all predictions of a learner.
struct TdLambdaParams {
  float lambda = 0.9f;
  float alpha = 0.1f;
  TraceKind trace = TraceKind::Accumulating;
};

// One transition seen by a weight set: m distinct active indices now and next, and the
// cumulant of prediction p at cumulant[p * cumulant_stride] (stride 0: one shared cumulant).
struct TdTransitionView {
  const int32_t* active = nullptr;
  const int32_t* next_active = nullptr;
  int32_t num_active = 0;
  const float* cumulant = nullptr;
  int64_t cumulant_stride = 0;
  TdTransition kind = TdTransition::Continue;
};

// Sum of w over the active indices, in list order.
inline float active_sum(const float* w, const int32_t* active, int32_t m) {
  float s = 0.0f;
  for (int32_t i = 0; i < m; ++i) s += w[active[i]];
  return s;
}

// Both sums of a transition in one loop: two independent chains, each in list order, so the
// results equal two active_sum calls while the additions of one hide the latency of the other.
inline void active_sums(const float* w, const int32_t* active, const int32_t* next, int32_t m,
                        float& v, float& v_next) {
  float s = 0.0f, s_next = 0.0f;
  for (int32_t i = 0; i < m; ++i) {
    s += w[active[i]];
    s_next += w[next[i]];
  }
  v = s;
  v_next = s_next;
}

// Updates predictions [p_begin, p_end) of one weight set: theta and trace are (P x n) row-major,
// gamma is (P), phi is the dense 0/1 form of t.active (n floats). Precondition: indices in
// [0, n) and distinct (checked at the learner's boundary); t.kind != Skip.
inline void td_lambda_rows(float* theta, float* trace, int64_t n, const float* gamma,
                           int64_t p_begin, int64_t p_end, const float* phi,
                           const TdTransitionView& t, const TdLambdaParams& params) {
  const bool bootstrap = t.kind != TdTransition::Terminal;
  const bool ends = t.kind != TdTransition::Continue;
  for (int64_t p = p_begin; p < p_end; ++p) {
    float* __restrict w = theta + p * n;
    float* __restrict e = trace + p * n;
    const float* __restrict f = phi;

    // The TD error from the weights before this update.
    const float v = active_sum(w, t.active, t.num_active);
    const float v_next = bootstrap ? active_sum(w, t.next_active, t.num_active) : 0.0f;
    const float g = gamma[p];
    const float delta = t.cumulant[p * t.cumulant_stride] + g * v_next - v;
    const float decay = g * params.lambda;
    const float step = params.alpha * delta;

    // One fused pass over the row: new trace, then the weight step along it.
    if (params.trace == TraceKind::Accumulating) {
      for (int64_t j = 0; j < n; ++j) {
        const float ej = decay * e[j] + f[j];
        w[j] += step * ej;
        e[j] = ej;
      }
    } else {
      for (int64_t j = 0; j < n; ++j) {
        const float ej = f[j] > 0.0f ? 1.0f : decay * e[j];
        w[j] += step * ej;
        e[j] = ej;
      }
    }

    // An episode's last transition: the next one starts with empty traces.
    if (ends)
      for (int64_t j = 0; j < n; ++j) e[j] = 0.0f;
  }
}

// The same update when predictions share traces. The trace recursion depends only on gamma, lambda
// and the features, so predictions with equal gamma have equal traces: keep one trace row per
// distinct gamma and update it once (td_trace_row), then step each prediction's weights along
// its group's row (td_weight_rows). Together they give bit for bit what td_lambda_rows gives.

// e <- decay e + phi (accumulating) or phi_j ? 1 : decay e_j (replacing), over n floats.
inline void td_trace_row(float* __restrict e, int64_t n, const float* __restrict phi, float decay,
                         TraceKind kind) {
  if (kind == TraceKind::Accumulating) {
    for (int64_t j = 0; j < n; ++j) e[j] = decay * e[j] + phi[j];
  } else {
    for (int64_t j = 0; j < n; ++j) e[j] = phi[j] > 0.0f ? 1.0f : decay * e[j];
  }
}

// theta_p <- theta_p + alpha delta_p e_{group[p]} for p in [p_begin, p_end); traces holds one
// row of n floats per group, already updated for this transition.
inline void td_weight_rows(float* theta, const float* traces, const int32_t* group, int64_t n,
                           const float* gamma, int64_t p_begin, int64_t p_end,
                           const TdTransitionView& t, float alpha) {
  const bool bootstrap = t.kind != TdTransition::Terminal;
  for (int64_t p = p_begin; p < p_end; ++p) {
    float* __restrict w = theta + p * n;
    const float* __restrict e = traces + group[p] * n;
    float v = 0.0f, v_next = 0.0f;
    if (bootstrap) {
      active_sums(w, t.active, t.next_active, t.num_active, v, v_next);
    } else {
      v = active_sum(w, t.active, t.num_active);
    }
    const float delta = t.cumulant[p * t.cumulant_stride] + gamma[p] * v_next - v;
    const float step = alpha * delta;
    // The weight pass, in blocks that prefetch the same block of the next row: its dot products
    // then gather from cache instead of waiting on memory for each scattered index.
    constexpr int64_t kBlock = 64;
    const float* next_row = p + 1 < p_end ? w + n : w;
    for (int64_t jb = 0; jb < n; jb += kBlock) {
      for (int64_t l = 0; l < kBlock; l += 16) __builtin_prefetch(next_row + jb + l, 1);
      const int64_t je = jb + kBlock < n ? jb + kBlock : n;
      for (int64_t j = jb; j < je; ++j) w[j] += step * e[j];
    }
  }
}

}  // namespace shoal
