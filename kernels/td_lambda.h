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

}  // namespace shoal
