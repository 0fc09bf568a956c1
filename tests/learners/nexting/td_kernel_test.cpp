// The batched TD(lambda) learners against the scalar reference: bit for bit, for any thread
// count and chunk, for both trace kinds and every kind of transition; and their boundary checks.
#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/rng.h"
#include "learners/nexting/td_agent_batch.h"
#include "learners/nexting/td_reference.h"
#include "learners/nexting/td_shared.h"
#include "test_util.h"

namespace shoal {
namespace {

using testing::ReferenceTd;

// m distinct random indices in [0, n) from a counter-based stream.
std::vector<int32_t> random_active(int64_t n, int32_t m, uint64_t seed, uint32_t t) {
  CounterRng rng(seed, 7, t, RngStream::Bench);
  std::vector<int32_t> out;
  while (static_cast<int32_t>(out.size()) < m) {
    const auto j = static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(n)));
    if (std::find(out.begin(), out.end(), j) == out.end()) out.push_back(j);
  }
  return out;
}

// A mix of transition kinds: mostly Continue, now and then an episode end or a skipped step.
TdTransition random_kind(uint64_t seed, uint32_t t) {
  const uint32_t u = CounterRng(seed, 9, t, RngStream::Bench).uniform_int(20);
  return u == 0   ? TdTransition::Terminal
         : u == 1 ? TdTransition::Truncated
         : u == 2 ? TdTransition::Skip
                  : TdTransition::Continue;
}

TdConfig make_config(TraceKind kind, int64_t n, int32_t m) {
  TdConfig c;
  c.gammas = {0.0f, 0.5f, 0.9f, 0.99f};
  c.lambda = 0.8f;
  c.alpha = 0.05f;
  c.trace = kind;
  c.num_features = n;
  c.num_active = m;
  return c;
}

// Runs a batch of agents for T steps with per-agent random features and rewards.

void run_agents(TdAgentBatch& batch, std::vector<ReferenceTd>* reference, int T,
                const ParallelConfig& parallel) {
  const int64_t A = batch.num_agents(), n = batch.num_features(), P = batch.num_predictions();
  const int32_t m = batch.config().num_active;
  std::vector<int32_t> active(A * m), next(A * m);
  std::vector<float> cumulant(A * P);
  std::vector<TdTransition> kind(A);
  for (int t = 0; t < T; ++t) {
    for (int64_t i = 0; i < A; ++i) {
      const auto a = random_active(n, m, i, t), b = random_active(n, m, i, t + 1);
      std::copy(a.begin(), a.end(), active.begin() + i * m);
      std::copy(b.begin(), b.end(), next.begin() + i * m);
      kind[i] = random_kind(i, t);
      CounterRng rng(i, 11, t, RngStream::Bench);
      for (int64_t p = 0; p < P; ++p) cumulant[i * P + p] = rng.uniform_float() - 0.3f;
      if (reference != nullptr) {
        std::vector<float> c(cumulant.begin() + i * P, cumulant.begin() + (i + 1) * P);
        (*reference)[i].update(a, c, b, kind[i]);
      }
    }
    batch.update(active, cumulant, next, kind, parallel);
  }
}

class TdAgentBatchTest : public ::testing::TestWithParam<std::tuple<TraceKind, int32_t>> {};

TEST_P(TdAgentBatchTest, MatchesScalarReferenceBitForBit) {
  const auto [kind, m] = GetParam();
  const TdConfig c = make_config(kind, 37, m);
  TdAgentBatch batch(c, 5);
  std::vector<ReferenceTd> ref;
  for (int i = 0; i < 5; ++i) ref.emplace_back(c.num_features, c.gammas, c.lambda, c.alpha, kind);
  run_agents(batch, &ref, 300, {});
  for (int i = 0; i < 5; ++i) {
    const auto w = batch.weights(i);
    const auto e = batch.traces(i);
    ASSERT_EQ(std::memcmp(w.data(), ref[i].theta.data(), w.size_bytes()), 0) << "agent " << i;
    ASSERT_EQ(std::memcmp(e.data(), ref[i].trace.data(), e.size_bytes()), 0) << "agent " << i;
  }
  // The run must have learnt something for the comparison to mean anything.
  EXPECT_NE(batch.weights(0)[3], 0.0f);
}

TEST_P(TdAgentBatchTest, SameForOneAndTwoThreadsAndAnyChunk) {
  const auto [kind, m] = GetParam();
  const TdConfig c = make_config(kind, 29, m);
  TdAgentBatch one(c, 9), two(c, 9), chunked(c, 9);
  run_agents(one, nullptr, 120, {1, 0});
  run_agents(two, nullptr, 120, {2, 0});
  run_agents(chunked, nullptr, 120, {2, 2});
  for (int i = 0; i < 9; ++i) {
    ASSERT_EQ(
        std::memcmp(one.weights(i).data(), two.weights(i).data(), one.weights(i).size_bytes()), 0);
    ASSERT_EQ(
        std::memcmp(one.weights(i).data(), chunked.weights(i).data(), one.weights(i).size_bytes()),
        0);
  }
}

INSTANTIATE_TEST_SUITE_P(TraceAndFeatures, TdAgentBatchTest,
                         ::testing::Combine(::testing::Values(TraceKind::Accumulating,
                                                              TraceKind::Replacing),
                                            ::testing::Values(1, 4)),
                         [](const auto& info) {
                           return std::string(to_string(std::get<0>(info.param))) + "_active" +
                                  std::to_string(std::get<1>(info.param));
                         });

// The shared weight set fed by several streams is the reference applied stream by stream.
TEST(TdShared, MatchesScalarReferenceAndThreads) {
  for (TraceKind kind : {TraceKind::Accumulating, TraceKind::Replacing}) {
    TdConfig c = make_config(kind, 41, 5);
    c.gammas = {0.0f, 0.5f, 0.9f, 0.5f, 0.99f, 0.0f, 0.5f};  // repeats share trace rows
    const int64_t E = 3, P = c.num_predictions(), m = c.num_active;
    TdShared one(c, E), two(c, E);
    ASSERT_EQ(one.num_trace_groups(), 4);
    ReferenceTd ref(c.num_features, c.gammas, c.lambda, c.alpha, kind);
    std::vector<std::vector<float>> ref_trace(E, std::vector<float>(P * c.num_features, 0.f));
    std::vector<int32_t> active(E * m), next(E * m);
    std::vector<float> cumulant(E * P);
    std::vector<TdTransition> k(E);
    for (int t = 0; t < 200; ++t) {
      for (int64_t s = 0; s < E; ++s) {
        const auto a = random_active(c.num_features, m, s, t);
        const auto b = random_active(c.num_features, m, s, t + 1);
        std::copy(a.begin(), a.end(), active.begin() + s * m);
        std::copy(b.begin(), b.end(), next.begin() + s * m);
        k[s] = random_kind(s, t);
        for (int64_t p = 0; p < P; ++p) cumulant[s * P + p] = 0.1f * static_cast<float>(p) - 0.2f;
        std::vector<float> cs(cumulant.begin() + s * P, cumulant.begin() + (s + 1) * P);
        ref.trace.swap(ref_trace[s]);
        ref.update(a, cs, b, k[s]);
        ref.trace.swap(ref_trace[s]);
      }
      one.update(active, cumulant, next, k, {1, 0});
      two.update(active, cumulant, next, k, {2, 1});
    }
    ASSERT_EQ(std::memcmp(one.weights().data(), ref.theta.data(), one.weights().size_bytes()), 0);
    ASSERT_EQ(std::memcmp(one.weights().data(), two.weights().data(), one.weights().size_bytes()),
              0);
    for (int64_t s = 0; s < E; ++s)
      for (int64_t p = 0; p < P; ++p)
        ASSERT_EQ(std::memcmp(one.trace(s, p).data(), ref_trace[s].data() + p * c.num_features,
                              one.trace(s, p).size_bytes()),
                  0);
  }
}

// K = 1 with lambda 0 is TD(0): one hand-computed step on a two-state chain.
TEST(TdAgentBatch, TdZeroHandComputedStep) {
  TdConfig c;
  c.gammas = {0.5f};
  c.lambda = 0.0f;
  c.alpha = 0.5f;
  c.num_features = 2;
  TdAgentBatch b(c, 1);
  b.weights(0)[1] = 4.0f;
  const std::vector<int32_t> s{0}, s_next{1};
  const std::vector<float> r{1.0f};
  const std::vector<TdTransition> k{TdTransition::Continue};
  b.update(s, r, s_next, k);
  // delta = 1 + 0.5 * 4 - 0 = 3; theta_0 = 0.5 * 3 = 1.5.
  EXPECT_EQ(b.weights(0)[0], 1.5f);
  EXPECT_EQ(b.weights(0)[1], 4.0f);
  // A terminal transition does not bootstrap: delta = 1 - 1.5, and clears the trace.
  const std::vector<TdTransition> end{TdTransition::Terminal};
  b.update(s, r, s_next, end);
  EXPECT_EQ(b.weights(0)[0], 1.5f + 0.5f * (1.0f - 1.5f));
  EXPECT_EQ(b.traces(0)[0], 0.0f);
}

TEST(TdConfig, BadValuesAreNamed) {
  using testing::error_message;
  auto bad = [](auto edit) {
    TdConfig c;
    c.num_features = 10;
    edit(c);
    return error_message<ConfigError>([&] { TdAgentBatch(c, 1); });
  };
  EXPECT_NE(bad([](TdConfig& c) {
              c.gammas = {0.5f, 1.0f};
            }).find("gammas[1] = 1 is outside [0, 1)"),
            std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.gammas = {-0.1f}; }).find("gammas[0] = -0.1"),
            std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.lambda = 1.5f; }).find("lambda = 1.5 is outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.lambda = -0.25f; }).find("lambda = -0.25"), std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.alpha = 0.0f; }).find("alpha = 0 must be"), std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.alpha = -1.0f; }).find("alpha = -1"), std::string::npos);
  EXPECT_NE(bad([](TdConfig& c) { c.num_active = 11; }).find("num_active = 11"), std::string::npos);
  EXPECT_NE(error_message<ConfigError>([] {
              td_config_from_json(nlohmann::json{{"gama", 0.1}}, TdConfig{});
            }).find("unknown key \"gama\""),
            std::string::npos);
}

TEST(TdAgentBatch, BadFeatureIndexChangesNothing) {
  using testing::error_message;
  TdConfig c = make_config(TraceKind::Accumulating, 8, 2);
  TdAgentBatch b(c, 2);
  const std::vector<float> r{1.0f, 1.0f};
  const std::vector<TdTransition> k(2, TdTransition::Continue);
  const std::vector<int32_t> good{0, 1, 2, 3};
  b.update(good, r, good, k);
  const std::vector<float> before(b.weights(0).data(), b.weights(1).data() + b.weights(1).size());

  const std::vector<int32_t> out_of_range{0, 1, 2, 8};
  EXPECT_NE(error_message<InvalidArgument>([&] {
              b.update(good, r, out_of_range, k);
            }).find("feature index 8 (row 1, position 1) is outside [0, 8)"),
            std::string::npos);
  const std::vector<int32_t> negative{-3, 1, 2, 3};
  EXPECT_NE(error_message<InvalidArgument>([&] {
              b.update(negative, r, good, k);
            }).find("feature index -3"),
            std::string::npos);
  const std::vector<int32_t> repeated{0, 0, 2, 3};
  EXPECT_NE(
      error_message<InvalidArgument>([&] { b.update(repeated, r, good, k); }).find("appears twice"),
      std::string::npos);
  const std::vector<int32_t> short_batch{0, 1};
  EXPECT_NE(error_message<InvalidArgument>([&] {
              b.update(short_batch, r, good, k);
            }).find("active has length 2, expected 4"),
            std::string::npos);
  const std::vector<float> after(b.weights(0).data(), b.weights(1).data() + b.weights(1).size());
  EXPECT_EQ(before, after);
}

}  // namespace
}  // namespace shoal
