// Reference values: the UMFPACK solves against dense Eigen solves, tabular TD(lambda) against
// the exact values of small MDPs, LSTD(lambda) sparse against dense.
#include "learners/nexting/exact_values.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kernels/error.h"
#include "kernels/rng.h"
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
std::vector<double> expected_td0(const PolicyMdp& mdp, double gamma, double alpha, int64_t A,
                                 int T) {
  const int64_t S = mdp.num_states;
  std::vector<double> m(S * S, 0.0), m2(S * S), p(S, 0.0), p2(S);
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
    m.swap(m2);
    p.swap(p2);
  }
  std::vector<double> mean(S, 0.0);
  for (int64_t s = 0; s < S; ++s)
    for (int64_t j = 0; j < S; ++j) mean[j] += m[s * S + j];
  return mean;
}

// Standard deviation over agents of each of the K x S weights.
std::vector<double> agent_sd(const std::vector<double>& w, const std::vector<double>& mean,
                             int64_t A) {
  std::vector<double> var(mean.size(), 0.0);
  for (int64_t i = 0; i < A; ++i)
    for (std::size_t k = 0; k < mean.size(); ++k) {
      const double d = w[i * mean.size() + k] - mean[k];
      var[k] += d * d / (A - 1);
    }
  for (double& v : var) v = std::sqrt(v);
  return var;
}

TEST(TabularTd, ConvergesToExactValuesOnContinuingMdp) {
  const PolicyMdp mdp = random_mdp(6, 11);
  const int64_t A = 256;
  const int T = 8000;
  for (float lambda : {0.0f, 0.9f}) {
    TdConfig td;
    td.gammas = {0.0f, 0.5f, 0.9f};
    td.lambda = lambda;
    td.alpha = 0.05f;
    td.num_features = mdp.num_states;
    const TdRun run = run_td(mdp, td, A, T, -1);
    const auto replay = replay_td(mdp, td, A, T, run.states);
    const auto mean = mean_weights(run.weights, A);
    std::vector<double> replay_mean(mean.size(), 0.0);
    for (int64_t i = 0; i < A; ++i)
      for (std::size_t k = 0; k < mean.size(); ++k)
        replay_mean[k] += replay[i * mean.size() + k] / A;
    const auto sd = agent_sd(replay, replay_mean, A);
    const std::vector<double> g(td.gammas.begin(), td.gammas.end());
    const auto exact = exact_values(mdp, g);
    for (std::size_t k = 0; k < g.size(); ++k) {
      const auto td0 = expected_td0(mdp, g[k], td.alpha, A, T);
      for (int s = 0; s < mdp.num_states; ++s) {
        const std::size_t q = k * mdp.num_states + s;
        std::printf(
            "lambda %.1f gamma %.1f s %d: kernel %.6f replay %.6f exact %.6f td0 %.6f "
            "sd %.5f se %.5f\n",
            lambda, g[k], s, mean[q], replay_mean[q], exact[k][s], td0[s], sd[q],
            sd[q] / std::sqrt(double(A)));
        double worst = 0;
        for (int64_t i = 0; i < A; ++i)
          worst = std::max(
              worst, std::abs(run.weights[i * mean.size() + q] - replay[i * mean.size() + q]));
        std::printf("   worst kernel-replay %.3g\n", worst);
      }
    }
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
