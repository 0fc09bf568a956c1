#pragma once
// The greedy fish policy of "Can Machines Learn like Fish" (its §6; docs/nexting.md): move to the
// adjacent open cell of highest value, ties broken uniformly at random. The value of a cell
// combines the agent's K predictions for it.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/parallel_for.h"
#include "envs/fish_maze/map_file.h"
#include "learners/nexting/td_agent_batch.h"

namespace shoal {

// How K predictions (one per timescale) become the one value the policy compares.
//   Mean: (1/K) sum_k v_k. The value of a single return, the one discounted by the mixture
//     (1/K) sum_k gamma_k^t, so greedy on it is greedy on a well-defined prediction; long
//     horizons weigh most, as their values are largest. The default.
//   Normalized: (1/K) sum_k (1 - gamma_k) v_k: every timescale on the scale of one reward per
//     step, so the short horizons count as much as the long ones.
//   Longest: the prediction with the largest gamma alone.
enum class ValueCombine : uint8_t { Mean, Normalized, Longest };

// What the policy rates a neighbour cell n by, per prediction k (then combined as above).
//   Step: r(c -> n) + gamma_k v_k(n), the value of the move into n (the default). The goal is
//     terminal, so its own learnt value stays 0; without its entry reward a fish next to the
//     exit would turn back to the positive cells it came from.
//   Cell: v_k(n) alone, the literal "adjacent cell of highest value".
enum class ValueLookahead : uint8_t { Step, Cell };
ValueLookahead parse_value_lookahead(const std::string& name);  // ConfigError on unknown
const char* to_string(ValueLookahead lookahead);

ValueCombine parse_value_combine(const std::string& name);  // ConfigError on an unknown name
const char* to_string(ValueCombine combine);

// Per-prediction weights w_k of the combined value sum_k w_k v_k.
std::vector<float> combine_weights(const std::vector<float>& gammas, ValueCombine combine);

// What a greedy fish sees of its maze: for each cell and move (MazeMap::neighbour's order, the
// env's actions) the cell it leads to and whether that is the goal, from the map file, and the
// rewards of the env's config ("step_reward", "goal_reward").
struct FishView {
  int32_t rows = 0, cols = 0;
  std::vector<int32_t> next;  // (cells x kMazeMoves)
  std::vector<uint8_t> goal;  // (cells x kMazeMoves) the move reaches the goal
  float step_reward = -1.0f, goal_reward = 100.0f;
  int32_t cells() const { return rows * cols; }
};
FishView fish_view(const MazeMap& map, const nlohmann::json& env_config);

// Writes the greedy action of every agent. cells: (A) current cell; feature_of_cell: (cells)
// the learner's feature index of each open cell (one-hot features over open cells);
// seed/episode/step: (A) the counter of the agent's policy stream (CounterRng(seed, episode, step,
// RngStream::Policy)). The result depends on each agent's own row only, so it is the same for any
// threads/chunk.
void fish_greedy_actions(const FishView& view, const TdAgentBatch& learner,
                         std::span<const float> weights, std::span<const int32_t> feature_of_cell,
                         std::span<const int32_t> cells, std::span<const uint64_t> seed,
                         std::span<const uint32_t> episode, std::span<const uint32_t> step,
                         std::span<int32_t> actions,
                         ValueLookahead lookahead = ValueLookahead::Step,
                         const ParallelConfig& parallel = {});

}  // namespace shoal
