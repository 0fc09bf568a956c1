#include "learners/nexting/fish_policy.h"

#include <algorithm>

#include "core/error.h"
#include "core/rng.h"

namespace shoal {

ValueLookahead parse_value_lookahead(const std::string& name) {
  if (name == "step") return ValueLookahead::Step;
  if (name == "cell") return ValueLookahead::Cell;
  throw ConfigError("value lookahead \"" + name + "\"; expected step or cell");
}

const char* to_string(ValueLookahead l) { return l == ValueLookahead::Step ? "step" : "cell"; }

ValueCombine parse_value_combine(const std::string& name) {
  if (name == "mean") return ValueCombine::Mean;
  if (name == "normalized") return ValueCombine::Normalized;
  if (name == "longest") return ValueCombine::Longest;
  throw ConfigError("value combine \"" + name + "\"; expected mean, normalized or longest");
}

const char* to_string(ValueCombine c) {
  switch (c) {
    case ValueCombine::Mean:
      return "mean";
    case ValueCombine::Normalized:
      return "normalized";
    case ValueCombine::Longest:
      return "longest";
  }
  return "?";
}

std::vector<float> combine_weights(const std::vector<float>& gammas, ValueCombine combine) {
  const auto k = static_cast<float>(gammas.size());
  std::vector<float> w(gammas.size(), 0.0f);
  if (combine == ValueCombine::Longest) {
    w[std::max_element(gammas.begin(), gammas.end()) - gammas.begin()] = 1.0f;
    return w;
  }
  for (std::size_t i = 0; i < gammas.size(); ++i)
    w[i] = combine == ValueCombine::Mean ? 1.0f / k : (1.0f - gammas[i]) / k;
  return w;
}

FishView fish_view(const MazeMap& map, const nlohmann::json& env_config) {
  FishView v;
  v.rows = map.rows;
  v.cols = map.cols;
  v.next.resize(static_cast<std::size_t>(map.num_cells()) * kMazeMoves);
  v.goal.resize(v.next.size());
  for (int32_t c = 0; c < map.num_cells(); ++c)
    for (int a = 0; a < kMazeMoves; ++a) {
      const int32_t n = map.neighbour(c, a);
      v.next[c * kMazeMoves + a] = n;
      v.goal[c * kMazeMoves + a] = map.cells[n] == MazeCell::Goal;
    }
  v.step_reward = env_config.at("step_reward").get<float>();
  v.goal_reward = env_config.at("goal_reward").get<float>();
  return v;
}

void fish_greedy_actions(const FishView& view, const TdAgentBatch& learner,
                         std::span<const float> weights, std::span<const int32_t> feature_of_cell,
                         std::span<const int32_t> cells, std::span<const uint64_t> seed,
                         std::span<const uint32_t> episode, std::span<const uint32_t> step,
                         std::span<int32_t> actions, ValueLookahead lookahead,
                         const ParallelConfig& parallel) {
  const int64_t A = learner.num_agents(), P = learner.num_predictions(), n = learner.num_features();
  const int32_t* next_of = view.next.data();
  const uint8_t* goal_of = view.goal.data();
  const float* gamma = learner.config().gammas.data();
  const bool step_value = lookahead == ValueLookahead::Step;
  parallel_for(A, parallel, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const float* theta = learner.weights(i).data();
      const int32_t cell = cells[i];

      // The combined value of each open neighbour; walls leave the fish in place and are no
      // candidate. Ties are exact float equality.
      int32_t best_actions[kMazeMoves];
      int num_best = 0;
      float best = 0.0f;
      for (int a = 0; a < kMazeMoves; ++a) {
        const int32_t next = next_of[cell * kMazeMoves + a];
        if (next == cell) continue;
        const float r = goal_of[cell * kMazeMoves + a] ? view.goal_reward : view.step_reward;
        const int32_t f = feature_of_cell[next];
        float v = 0.0f;
        for (int64_t p = 0; p < P; ++p)
          v += weights[p] * (step_value ? r + gamma[p] * theta[p * n + f] : theta[p * n + f]);
        if (num_best == 0 || v > best) {
          best = v;
          num_best = 0;
        }
        if (v == best) best_actions[num_best++] = a;
      }

      // A random pick among the best, from the agent's own policy stream.
      CounterRng rng(seed[i], episode[i], step[i], RngStream::Policy);
      const uint32_t pick = num_best > 1 ? rng.uniform_int(static_cast<uint32_t>(num_best)) : 0;
      actions[i] = num_best > 0 ? best_actions[pick] : 0;
    }
  });
}

}  // namespace shoal
