// BfsPlanner::plan against a brute-force enumeration of every node of the depth-5 tree (4 + 16 +
// 64 + 256 + 1024 = 1,364 action sequences), each rolled out and scored with the plain-loop
// references of wm_reference.h, and against the tie rule of docs/world_model.md: among nodes of
// equal score the shallower wins, then the lower action sequence (first action most significant).
#include "learners/world_model/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "core/rng.h"
#include "wm_reference.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

constexpr std::int64_t kDepth = 5;
constexpr std::int64_t kGames = 32;
constexpr double kTolerance = 1e-4;  // float planner vs reference: rounding, far below this

struct Node {
  std::vector<std::int32_t> actions;
  double logit;
};

// Every node in the order of the tie rule: depth 1 first, within a depth by the base-A number
// of its action sequence.
std::vector<Node> enumerate_nodes(const WorldModel& m, const float* p, const std::vector<float>& h0,
                                  const std::vector<float>& goal) {
  const std::int32_t na = static_cast<std::int32_t>(m.shape().num_actions);
  std::vector<Node> nodes;
  std::vector<std::vector<std::int32_t>> level = {{}};
  std::vector<std::vector<float>> latents = {h0};
  for (std::int64_t d = 1; d <= kDepth; ++d) {
    std::vector<std::vector<std::int32_t>> next;
    std::vector<std::vector<float>> next_latents;
    for (std::size_t k = 0; k < level.size(); ++k)
      for (std::int32_t a = 0; a < na; ++a) {
        auto seq = level[k];
        seq.push_back(a);
        next_latents.push_back(testing::reference_step(m, p, latents[k], a));
        nodes.push_back({seq, testing::reference_goal_logit(m, p, next_latents.back(), goal)});
        next.push_back(seq);
      }
    level.swap(next);
    latents.swap(next_latents);
  }
  return nodes;
}

std::vector<float> random_latent(std::int64_t n, std::uint32_t game, std::uint32_t which) {
  CounterRng rng(31, game, which, RngStream::Bench);
  std::vector<float> v(n);
  for (auto& x : v) x = 2.0f * rng.uniform_float() - 1.0f;
  return v;
}

struct Outcome {
  std::int64_t clear = 0;  // games whose best node stands out from every non-tied node
};

// Plans kGames random (latent, goal) pairs and checks each against the enumeration; `chosen`
// receives the planner's action sequences.
void check_against_enumeration(const WorldModel& m, const ParamVector& p, Outcome& outcome,
                               std::vector<std::vector<std::int32_t>>& chosen) {
  const std::int64_t lat = m.shape().latent;
  std::vector<float> z(lat * kGames), zg(lat * kGames);
  for (std::int64_t g = 0; g < kGames; ++g) {
    const auto a = random_latent(lat, static_cast<std::uint32_t>(g), 0);
    const auto b = random_latent(lat, static_cast<std::uint32_t>(g), 1);
    std::copy(a.begin(), a.end(), z.begin() + g * lat);
    std::copy(b.begin(), b.end(), zg.begin() + g * lat);
  }
  const BfsPlanner planner(m, p.data(), kDepth);
  EXPECT_EQ(planner.nodes(), 1364);
  const PlanBatch plan = planner.plan(z.data(), zg.data(), kGames, {2, 0});
  for (std::int64_t g = 0; g < kGames; ++g) {
    const std::vector<float> h0(z.begin() + g * lat, z.begin() + (g + 1) * lat);
    const std::vector<float> goal(zg.begin() + g * lat, zg.begin() + (g + 1) * lat);
    const auto nodes = enumerate_nodes(m, p.data(), h0, goal);
    EXPECT_EQ(nodes.size(), 1364u);
    // The rule: the first node (in enumeration order) with the highest score.
    std::size_t best = 0;
    for (std::size_t k = 1; k < nodes.size(); ++k)
      if (nodes[k].logit > nodes[best].logit) best = k;
    const double top = nodes[best].logit;
    bool clear = true;
    for (const auto& n : nodes)
      if (n.logit != top && n.logit > top - kTolerance) clear = false;

    const std::int64_t len = plan.length[g];
    ASSERT_GE(len, 1);
    ASSERT_LE(len, kDepth);
    std::vector<std::int32_t> got(plan.actions.begin() + g * kDepth,
                                  plan.actions.begin() + g * kDepth + len);
    for (std::int64_t t = len; t < kDepth; ++t) EXPECT_EQ(plan.actions[g * kDepth + t], -1);
    chosen.push_back(got);
    // Whatever the rounding, the chosen node must score within tolerance of the best one ...
    const auto it =
        std::find_if(nodes.begin(), nodes.end(), [&](const Node& n) { return n.actions == got; });
    ASSERT_NE(it, nodes.end());
    EXPECT_GE(it->logit, top - kTolerance) << "game " << g;
    EXPECT_NEAR(plan.prob[g], 1.0 / (1.0 + std::exp(-it->logit)), 1e-5) << "game " << g;
    // ... and be exactly the rule's node where no other score comes close.
    if (clear) {
      ++outcome.clear;
      EXPECT_EQ(got, nodes[best].actions) << "game " << g;
    }
  }
}

TEST(BfsPlanner, MatchesBruteForceEnumerationOnARandomModel) {
  const WorldModel m(testing::small_shape());
  const ParamVector p = testing::random_params(m, 5);
  Outcome outcome;
  std::vector<std::vector<std::int32_t>> chosen;
  check_against_enumeration(m, p, outcome, chosen);
  // Most games must be decided by a clear margin, or the exact comparison checks little.
  EXPECT_GE(outcome.clear, kGames * 3 / 4);
}

// A model with exact ties: action 0 leaves the latent unchanged (its update gate saturates to
// exactly 1, so h' = 1 * h + 0 * c), and action 3 is a copy of action 2. A sequence containing a
// 0 then scores exactly like the shorter one without it, and a 3 like a 2 in its place, so the
// tie rule never chooses a 0 (a shallower node ties with it) nor a 3 (a lower sequence ties),
// except the plan "0" alone when the start latent itself scores best.
TEST(BfsPlanner, TiesGoToTheShallowerThenTheLowerSequence) {
  const WorldModel m(testing::small_shape());
  ParamVector p = testing::random_params(m, 6);
  const auto& g = m.gru();
  const std::int64_t n = g.hidden();
  for (std::int64_t i = 0; i < n; ++i) p[g.wgx().offset + 0 * 2 * n + n + i] = 40.0f;
  for (std::int64_t i = 0; i < 2 * n; ++i)
    p[g.wgx().offset + 3 * 2 * n + i] = p[g.wgx().offset + 2 * 2 * n + i];
  for (std::int64_t i = 0; i < n; ++i)
    p[g.wcx().offset + 3 * n + i] = p[g.wcx().offset + 2 * n + i];
  Outcome outcome;
  std::vector<std::vector<std::int32_t>> chosen;
  check_against_enumeration(m, p, outcome, chosen);
  EXPECT_GE(outcome.clear, kGames * 3 / 4);
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    std::string plan;
    for (std::int32_t a : chosen[k]) plan += std::to_string(a);
    // The one exception: "0" alone, the start latent itself scoring best (no depth-0 node).
    if (plan == "0") continue;
    EXPECT_EQ(plan.find('0'), std::string::npos)
        << "game " << k << ": plan " << plan << " has a no-op, a shallower node scores the same";
    EXPECT_EQ(plan.find('3'), std::string::npos)
        << "game " << k << ": plan " << plan << " has a 3 where the equal, lower 2 fits";
  }
}

// Every node scoring the same (G's output weights zero): the first node, action 0 at depth 1.
TEST(BfsPlanner, AllEqualScoresGiveTheFirstNode) {
  const WorldModel m(testing::small_shape());
  ParamVector p = testing::random_params(m, 7);
  const auto& w2 = m.goal_fc2().weight();
  std::fill(p.begin() + w2.offset, p.begin() + w2.offset + w2.size(), 0.0f);
  const std::int64_t lat = m.shape().latent;
  const auto z = random_latent(lat, 0, 0), zg = random_latent(lat, 0, 1);
  const BfsPlanner planner(m, p.data(), kDepth);
  const PlanBatch plan = planner.plan(z.data(), zg.data(), 1, {1, 0});
  EXPECT_EQ(plan.length[0], 1);
  EXPECT_EQ(plan.actions[0], 0);
}

}  // namespace
}  // namespace shoal::wm
