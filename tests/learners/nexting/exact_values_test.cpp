// Reference values: the UMFPACK solves against dense Eigen solves, tabular TD(lambda) against
// the exact values of small MDPs, LSTD(lambda) sparse against dense.
#include "learners/nexting/exact_values.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/rng.h"
#include "learners/nexting/lstd.h"
#include "learners/nexting/td_agent_batch.h"
#include "test_util.h"

namespace shoal {
namespace {

// A continuing MDP under a fixed policy: from each of S states, three successors with random
// probabilities; reward r(s) on leaving s.
PolicyMdp random_mdp(int32_t S, uint64_t seed) {
  PolicyMdp mdp;
  mdp.num_states = S;
  for (int32_t s = 0; s < S; ++s) {
    CounterRng rng(seed, s, 0, RngStream::Bench);
    double w[3], total = 0;
    for (double& x : w) total += (x = 0.2 + rng.uniform_float());
    for (int k = 0; k < 3; ++k)
      mdp.transitions.push_back({s, static_cast<int32_t>((s * 3 + k * 5 + 1) % S), w[k] / total});
    mdp.reward.push_back(2.0 * rng.uniform_float() - 1.0);
  }
  return mdp;
}

// Sutton's random walk: states 1..5 between two terminals 0 and 6, +1 for stepping into 6.
PolicyMdp random_walk() {
  PolicyMdp mdp;
  mdp.num_states = 7;
  mdp.reward.assign(7, 0.0);
  for (int32_t s = 1; s <= 5; ++s) {
    mdp.transitions.push_back({s, s - 1, 0.5});
    mdp.transitions.push_back({s, s + 1, 0.5});
  }
  mdp.reward[5] = 0.5;
  return mdp;
}

Eigen::VectorXd dense_value(const PolicyMdp& mdp, double gamma) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(mdp.num_states, mdp.num_states);
  for (const auto& t : mdp.transitions) a(t.from, t.to) -= gamma * t.probability;
  return a.fullPivLu().solve(Eigen::Map<const Eigen::VectorXd>(mdp.reward.data(), mdp.num_states));
}

TEST(ExactValues, UmfpackMatchesDenseSolveForEveryGamma) {
  const PolicyMdp mdp = random_mdp(40, 3);
  DiscountedValueSolver solver(mdp);
  for (double g : {0.0, 0.2, 0.5, 0.9, 0.975}) {
    const auto v = solver.solve(g);
    const Eigen::VectorXd d = dense_value(mdp, g);
    for (int s = 0; s < mdp.num_states; ++s) EXPECT_NEAR(v[s], d[s], 1e-10) << "gamma " << g;
  }
  EXPECT_EQ(solver.numeric_factorizations(), 5);
  // gamma = 0: the value is the immediate reward.
  const auto v0 = solver.solve(0.0);
  for (int s = 0; s < mdp.num_states; ++s) EXPECT_DOUBLE_EQ(v0[s], mdp.reward[s]);
}

TEST(ExactValues, RandomWalkClosedForm) {
  // Undiscounted, the value of state s is the probability s / 6 of ending on the right.
  const auto v = exact_values(random_walk(), std::vector<double>{1.0})[0];
  for (int s = 1; s <= 5; ++s) EXPECT_NEAR(v[s], s / 6.0, 1e-12);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_EQ(v[6], 0.0);
}

TEST(ExactValues, BadInputIsNamed) {
  using testing::error_message;
  PolicyMdp mdp = random_walk();
  mdp.transitions.push_back({2, 9, 0.1});
  EXPECT_NE(error_message<InvalidArgument>([&] {
              DiscountedValueSolver{mdp};
            }).find("2 -> 9 has a state outside [0, 7)"),
            std::string::npos);
  mdp = random_walk();
  mdp.transitions.push_back({2, 3, 0.25});
  EXPECT_NE(error_message<InvalidArgument>([&] {
              DiscountedValueSolver{mdp};
            }).find("out of state 2 sum to 1.25"),
            std::string::npos);
  DiscountedValueSolver ok(random_walk());
  EXPECT_NE(error_message<InvalidArgument>([&] { ok.solve(1.5); }).find("gamma = 1.5"),
            std::string::npos);
}

// A run of A tabular agents of K timescales on an MDP for T steps (restarting at `start` after
// a terminal; start -1: agent i starts in state i mod S): every agent's final weights (A x K x S)
// and the states each visited, (T + 1) x A, for the replay below.
struct TdRun {
  std::vector<float> weights;
  std::vector<int32_t> states;
};

TdRun run_td(const PolicyMdp& mdp, const TdConfig& td, int64_t A, int T, int32_t start) {
  // Successor lists for sampling.
  std::vector<std::vector<std::pair<int32_t, double>>> next(mdp.num_states);
  for (const auto& t : mdp.transitions) next[t.from].push_back({t.to, t.probability});
  TdAgentBatch batch(td, A);
  TdRun run;
  std::vector<int32_t> s(A), s_next(A);
  for (int64_t i = 0; i < A; ++i)
    s[i] = start >= 0 ? start : static_cast<int32_t>(i % mdp.num_states);
  run.states = s;
  std::vector<float> r(A);
  std::vector<TdTransition> kind(A);
  for (int t = 0; t < T; ++t) {
    for (int64_t i = 0; i < A; ++i) {
      double u = CounterRng(i, 0, t, RngStream::Bench).uniform_float(), acc = 0;
      s_next[i] = next[s[i]].back().first;
      for (const auto& [to, p] : next[s[i]])
        if (u < (acc += p)) {
          s_next[i] = to;
          break;
        }
      r[i] = static_cast<float>(mdp.reward[s[i]]);
      kind[i] = next[s_next[i]].empty() ? TdTransition::Terminal : TdTransition::Continue;
    }
    batch.update(s, r, s_next, kind, {2, 0});
    run.states.insert(run.states.end(), s_next.begin(), s_next.end());
    for (int64_t i = 0; i < A; ++i) s[i] = kind[i] == TdTransition::Terminal ? start : s_next[i];
  }
  for (int64_t i = 0; i < A; ++i)
    run.weights.insert(run.weights.end(), batch.weights(i).begin(), batch.weights(i).end());
  return run;
}

// The agents' mean weights, (K x S).
std::vector<double> mean_weights(const std::vector<float>& w, int64_t A) {
  std::vector<double> mean(w.size() / A, 0.0);
  for (int64_t i = 0; i < A; ++i)
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += w[i * mean.size() + k] / A;
  return mean;
}

// Tabular TD(lambda) with accumulating traces, written out in double precision on the
// transitions a run saw (independent of the kernel): (A x K x S) weights. Only for continuing
// runs (no terminals), which is what the test below gives it.
std::vector<double> replay_td(const PolicyMdp& mdp, const TdConfig& td, int64_t A, int T,
                              const std::vector<int32_t>& states) {
  const int64_t S = mdp.num_states, K = td.num_predictions();
  const double alpha = td.alpha, lambda = td.lambda;
  std::vector<double> out(A * K * S, 0.0), e(K * S);
  for (int64_t i = 0; i < A; ++i) {
    double* w = out.data() + i * K * S;
    std::fill(e.begin(), e.end(), 0.0);
    for (int t = 0; t < T; ++t) {
      const int32_t s = states[t * A + i], s2 = states[(t + 1) * A + i];
      const double r = static_cast<float>(mdp.reward[s]);
      for (int64_t k = 0; k < K; ++k) {
        const double g = td.gammas[k];
        double* wk = w + k * S;
        double* ek = e.data() + k * S;
        const double delta = r + g * wk[s2] - wk[s];
        for (int64_t j = 0; j < S; ++j) ek[j] *= g * lambda;
        ek[s] += 1.0;
        for (int64_t j = 0; j < S; ++j) wk[j] += alpha * delta * ek[j];
      }
    }
  }
  return out;
}

// E[theta_T] of tabular TD(0) over the start distribution of the run (agent i in state
// i mod S), exactly: the update theta' = (I + alpha phi_s (gamma phi_s' - phi_s)^T) theta +
// alpha r_s phi_s is affine in theta, so m_t(s) = E[theta_t 1{s_t = s}] follows the linear
// recursion m_{t+1}(s') = sum_s P(s, s') (M(s, s') m_t(s) + alpha r_s phi_s Pr(s_t = s)).
// Also the states' visit frequencies over the T steps.
struct Td0Expectation {
  std::vector<double> mean, visits;
};

Td0Expectation expected_td0(const PolicyMdp& mdp, double gamma, double alpha, int64_t A, int T) {
  const int64_t S = mdp.num_states;
  std::vector<double> m(S * S, 0.0), m2(S * S), p(S, 0.0), p2(S);
  Td0Expectation out{std::vector<double>(S, 0.0), std::vector<double>(S, 0.0)};
  for (int64_t i = 0; i < A; ++i) p[i % S] += 1.0 / A;
  for (int t = 0; t < T; ++t) {
    std::fill(m2.begin(), m2.end(), 0.0);
    std::fill(p2.begin(), p2.end(), 0.0);
    for (const auto& tr : mdp.transitions) {
      const int32_t s = tr.from, s2 = tr.to;
      const double q = tr.probability;
      const double* ms = m.data() + s * S;
      double* mo = m2.data() + s2 * S;
      const double r = static_cast<float>(mdp.reward[s]);
      for (int64_t j = 0; j < S; ++j) mo[j] += q * ms[j];
      mo[s] += q * alpha * (r * p[s] + gamma * ms[s2] - ms[s]);
      p2[s2] += q * p[s];
    }
    for (int64_t s = 0; s < S; ++s) out.visits[s] += p[s] / T;
    m.swap(m2);
    p.swap(p2);
  }
  for (int64_t s = 0; s < S; ++s)
    for (int64_t j = 0; j < S; ++j) out.mean[j] += m[s * S + j];
  return out;
}

// Standard deviation over agents of each of the K x S weights.
std::vector<double> agent_sd(const std::vector<double>& w, const std::vector<double>& mean,
                             int64_t A) {
  std::vector<double> var(mean.size(), 0.0);
  for (int64_t i = 0; i < A; ++i)
    for (std::size_t k = 0; k < mean.size(); ++k) {
      const double d = w[i * mean.size() + k] - mean[k];
      var[k] += d * d / static_cast<double>(A - 1);
    }
  for (double& v : var) v = std::sqrt(v);
  return var;
}

// The continuing MDP of the tests below: 6 states, rewards in [-1, 1], gammas 0, 0.5, 0.9,
// alpha 0.05, 256 agents for 8000 steps.
constexpr int64_t kAgents = 256;
constexpr int kSteps = 8000;
TdConfig continuing_config(const PolicyMdp& mdp, float lambda) {
  TdConfig td;
  td.gammas = {0.0f, 0.5f, 0.9f};
  td.lambda = lambda;
  td.alpha = 0.05f;
  td.num_features = mdp.num_states;
  return td;
}
const PolicyMdp& continuing_mdp() {
  static const PolicyMdp mdp = random_mdp(6, 11);
  return mdp;
}
// One run per lambda, shared by the two tests below (the run is most of their time).
const TdRun& continuing_run(float lambda) {
  static std::map<float, TdRun> runs;
  auto it = runs.find(lambda);
  if (it == runs.end()) {
    const TdConfig td = continuing_config(continuing_mdp(), lambda);
    it = runs.emplace(lambda, run_td(continuing_mdp(), td, kAgents, kSteps, -1)).first;
  }
  return it->second;
}

// The kernel (float) against the double-precision replay of the same transitions, weight by
// weight. The bound, from float rounding: an update rounds each of its ~8 operations on
// quantities below M = max |v| + max |r| (weights stay near the values; a TD error is at most
// |r| + |v| + |v'|) to 2^-24 relative, so it adds at most 8 * 2^-24 * M of error per touched
// weight, and with traces up to 1 / (1 - gamma lambda) times that. An error is damped when its
// state's TD error corrects it: state s is updated with frequency d(s), each update removing a
// fraction alpha (1 - gamma) of it, so only the last 1 / (alpha d_min (1 - gamma)) updates
// contribute. Summing them all with one sign gives
//   tol = 8 * 2^-24 * M / ((1 - gamma lambda) alpha d_min (1 - gamma)),
// 1.2e-2 at gamma 0.9, lambda 0.9 (d_min = 0.138; the old bound, 0.3, is 26 times that) and
// 2.2e-3 at lambda 0; the measured worst difference is 1.8e-6 (the roundings of both signs
// mostly cancel). Running the kernel with replacing traces where accumulating ones were asked
// for moves the means by at most 0.2 of the old bound, which passed it; this test fails on it.
TEST(TabularTd, KernelMatchesDoublePrecisionReplay) {
  const PolicyMdp& mdp = continuing_mdp();
  const int64_t S = mdp.num_states;
  for (float lambda : {0.0f, 0.9f}) {
    const TdConfig td = continuing_config(mdp, lambda);
    const TdRun& run = continuing_run(lambda);
    const auto replay = replay_td(mdp, td, kAgents, kSteps, run.states);
    double max_r = 0;
    for (double r : mdp.reward) max_r = std::max(max_r, std::abs(r));
    for (int64_t k = 0; k < td.num_predictions(); ++k) {
      const double g = td.gammas[k];
      const auto v = exact_values(mdp, std::vector<double>{g})[0];
      const auto e = expected_td0(mdp, g, td.alpha, kAgents, kSteps);
      double max_v = 0, d_min = 1;
      for (int64_t s = 0; s < S; ++s) max_v = std::max(max_v, std::abs(v[s]));
      for (double d : e.visits) d_min = std::min(d_min, d);
      const double tol = 8 * std::ldexp(1.0, -24) * (max_v + max_r) /
                         ((1 - g * lambda) * td.alpha * d_min * (1 - g));
      for (int64_t i = 0; i < kAgents; ++i)
        for (int64_t s = 0; s < S; ++s) {
          const std::size_t q = (i * td.num_predictions() + k) * S + s;
          ASSERT_NEAR(run.weights[q], replay[q], tol)
              << "lambda " << lambda << " gamma " << g << " agent " << i << " state " << s;
        }
    }
  }
}

// The agents' mean against E[theta_T], which is exact for TD(0) (expected_td0), and that
// expectation against the exact values. The mean of 256 independent agents is normal to a good
// approximation with standard error sd / 16 (sd over the agents, 0.09-0.16 at gamma 0.9), so
// 5 standard errors (0.03-0.05 at gamma 0.9; a miss once in 1.7 million) bounds the noise. The
// remaining gap E[theta_T] - v is the bias of a constant step on a Markov stream (the update's
// state is correlated with the weights it reads): exactly computed, 0.047 at most at gamma 0.9
// with alpha 0.05, and proportional to alpha, so a tenth of the step leaves a tenth of it.
// (With lambda > 0 the update multiplies weights by traces, the recursion does not close, and
// no exact expectation is available: the replay test above holds that kernel to the algorithm.)
TEST(TabularTd, Td0MeanMatchesItsExactExpectationAndTheValues) {
  const PolicyMdp& mdp = continuing_mdp();
  const int64_t S = mdp.num_states;
  const TdConfig td = continuing_config(mdp, 0.0f);
  const TdRun& run = continuing_run(0.0f);
  const auto mean = mean_weights(run.weights, kAgents);
  std::vector<double> w(run.weights.begin(), run.weights.end());
  const auto sd = agent_sd(w, mean, kAgents);
  for (int64_t k = 0; k < td.num_predictions(); ++k) {
    const double g = td.gammas[k];
    const auto v = exact_values(mdp, std::vector<double>{g})[0];
    const auto e = expected_td0(mdp, g, td.alpha, kAgents, kSteps);
    // 40 times the steps: the expected iterate approaches its limit by a factor
    // 1 - alpha d (1 - gamma) per step, so a tenth of alpha needs more than ten times as many.
    const auto e_small = expected_td0(mdp, g, td.alpha / 10, kAgents, 40 * kSteps);
    double bias = 0, bias_small = 0;
    for (int64_t s = 0; s < S; ++s) {
      const std::size_t q = k * S + s;
      const double se = sd[q] / std::sqrt(static_cast<double>(kAgents));
      EXPECT_NEAR(mean[q], e.mean[s], 5 * se + 1e-6) << "gamma " << g << " state " << s;
      bias = std::max(bias, std::abs(e.mean[s] - v[s]));
      bias_small = std::max(bias_small, std::abs(e_small.mean[s] - v[s]));
    }
    // O(alpha): a tenth of the step, about a tenth of the bias (0.2: room for the O(alpha^2)
    // term); at gamma 0 there is none (each weight is an average of its state's rewards).
    EXPECT_LE(bias_small, 0.2 * bias + 1e-9) << "gamma " << g;
  }
}

TEST(TabularTd, ConvergesToExactValuesOnEpisodicRandomWalk) {
  const PolicyMdp mdp = random_walk();
  TdConfig td;
  td.gammas = {0.0f, 0.5f, 0.9f, 0.99f};
  td.lambda = 0.9f;
  td.alpha = 0.02f;
  td.num_features = mdp.num_states;
  const auto mean = mean_weights(run_td(mdp, td, 256, 8000, 3).weights, 256);
  const std::vector<double> g(td.gammas.begin(), td.gammas.end());
  const auto exact = exact_values(mdp, g);
  for (std::size_t k = 0; k < g.size(); ++k)
    for (int s = 1; s <= 5; ++s)
      EXPECT_NEAR(mean[k * mdp.num_states + s], exact[k][s], 0.03)
          << "gamma " << g[k] << " s " << s;
}

// LSTD(lambda) on a stream of sparse binary features: the UMFPACK solve against a dense
// accumulation and solve written independently here.
TEST(Lstd, SparseSolveMatchesDenseEigen) {
  const int64_t n = 12;
  const int32_t m = 3;
  const double gamma = 0.8, lambda = 0.7;
  Lstd lstd(n, gamma, lambda);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n), e = Eigen::VectorXd::Zero(n);
  auto features = [&](int t) {
    std::vector<int32_t> f;
    CounterRng rng(3, 0, t, RngStream::Bench);
    while (static_cast<int32_t>(f.size()) < m) {
      const auto j = static_cast<int32_t>(rng.uniform_int(n));
      if (std::find(f.begin(), f.end(), j) == f.end()) f.push_back(j);
    }
    return f;
  };
  for (int t = 0; t < 400; ++t) {
    const auto f = features(t), f_next = features(t + 1);
    const double r = std::sin(0.3 * t);
    const TdTransition kind = t % 37 == 36 ? TdTransition::Terminal : TdTransition::Continue;
    lstd.add(f, r, f_next, kind);
    Eigen::VectorXd phi = Eigen::VectorXd::Zero(n), phi_next = Eigen::VectorXd::Zero(n);
    for (int32_t j : f) phi[j] = 1;
    for (int32_t j : f_next) phi_next[j] = 1;
    e = gamma * lambda * e + phi;
    a += e * (phi - (kind == TdTransition::Terminal ? 0.0 : gamma) * phi_next).transpose();
    b += e * r;
    if (kind != TdTransition::Continue) e.setZero();
  }
  const auto theta = lstd.solve();
  const Eigen::VectorXd dense = a.fullPivLu().solve(b);
  ASSERT_GT(dense.norm(), 0.1);
  for (int64_t j = 0; j < n; ++j) EXPECT_NEAR(theta[j], dense[j], 1e-8 * (1 + dense.norm()));
}

// Tabular LSTD on a long stream approaches the exact values (certainty equivalence).
TEST(Lstd, TabularApproachesExactValues) {
  const PolicyMdp mdp = random_mdp(6, 5);
  std::vector<std::vector<std::pair<int32_t, double>>> next(mdp.num_states);
  for (const auto& t : mdp.transitions) next[t.from].push_back({t.to, t.probability});
  Lstd lstd(mdp.num_states, 0.5, 0.5);
  int32_t s = 0;
  for (int t = 0; t < 20000; ++t) {
    double u = CounterRng(1, 0, t, RngStream::Bench).uniform_float(), acc = 0;
    int32_t to = next[s].back().first;
    for (const auto& [c, p] : next[s])
      if (u < (acc += p)) {
        to = c;
        break;
      }
    lstd.add(std::vector<int32_t>{s}, mdp.reward[s], std::vector<int32_t>{to},
             TdTransition::Continue);
    s = to;
  }
  const auto theta = lstd.solve();
  const auto exact = exact_values(mdp, std::vector<double>{0.5})[0];
  for (int j = 0; j < mdp.num_states; ++j) EXPECT_NEAR(theta[j], exact[j], 0.05);
}

TEST(Lstd, BadInputIsNamed) {
  using testing::error_message;
  EXPECT_NE(error_message<ConfigError>([] { Lstd(4, 1.0, 0.5); }).find("gamma = 1"),
            std::string::npos);
  EXPECT_NE(error_message<ConfigError>([] { Lstd(4, 0.5, 2.0); }).find("lambda = 2"),
            std::string::npos);
  Lstd l(4, 0.5, 0.5);
  EXPECT_NE(error_message<InvalidArgument>([&] {
              l.add(std::vector<int32_t>{4}, 0.0, std::vector<int32_t>{0}, TdTransition::Continue);
            }).find("index 4 is outside [0, 4)"),
            std::string::npos);
  // A feature never seen leaves A singular.
  l.add(std::vector<int32_t>{0}, 1.0, std::vector<int32_t>{1}, TdTransition::Continue);
  EXPECT_NE(error_message<Error>([&] { l.solve(); }).find("singular"), std::string::npos);
}

}  // namespace
}  // namespace shoal
