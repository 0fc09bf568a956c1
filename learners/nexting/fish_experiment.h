#pragma once
// The fish maze experiment of the report "Can Machines Learn like Fish" (its §6
// protocol; docs/nexting.md): batches of greedy fish that learn their
// cell values online with (multi-timescale) TD(lambda) while they swim, trial after trial, with
// values kept across trials.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"
#include "learners/nexting/fish_policy.h"
#include "learners/nexting/td_agent_batch.h"

namespace shoal {

// A batch of fish on one maze, all starting every trial at `start_cell` (-1: the env's uniform
// draw over the map's start states), each with its own weights. One call of step() is one
// env step of every fish: greedy actions, the env step (NextStep autoreset), then one TD update
// per fish. The reset step that follows an episode's end is no transition (TdTransition::Skip),
// the end itself is Terminal (goal) or Truncated (time limit).
class FishSchool {
 public:
  struct Options {
    TdConfig td;  // num_features/num_active are set from the maze
    int64_t num_fish = 1;
    int32_t start_cell = -1;
    uint64_t seed = 0;   // fish i uses seed + i for the env and for its policy stream
    int32_t trials = 5;  // fish stop learning after this many episodes
    ValueCombine combine = ValueCombine::Mean;
    ValueLookahead lookahead = ValueLookahead::Step;
    // Initial weights uniform in [-init_noise, init_noise] (the report's "slightly different
    // starting values"), drawn from the fish's policy stream at episode 2^32 - 1; 0: all zero.
    float init_noise = 0.0f;
    nlohmann::json env_config = nlohmann::json::object();  // FishMaze-v0 config overrides
    ParallelConfig parallel;
  };
  explicit FishSchool(const Options& options);
  ~FishSchool();

  void step();
  // Whether every fish has finished its trials.
  bool done() const { return finished_ == num_fish_; }
  int64_t num_fish() const { return num_fish_; }
  // (fish x trials) dead-end entries, episode lengths and whether the goal was reached.
  const std::vector<int32_t>& errors() const { return errors_; }
  const std::vector<int32_t>& lengths() const { return lengths_; }
  const std::vector<uint8_t>& reached_goal() const { return reached_; }
  const TdAgentBatch& learner() const { return *learner_; }
  // What the fish see of the maze (FishView).
  const FishView& view() const { return view_; }
  // The learner's feature (one-hot index) of each cell of the map; -1 for walls. Only open
  // cells get weights, so a fish's update touches 4x fewer floats than one-hot over the grid.
  const std::vector<int32_t>& feature_of_cell() const { return feature_of_cell_; }

 private:
  int64_t num_fish_;
  int32_t trials_;
  ParallelConfig parallel_;
  std::unique_ptr<BatchEnv> env_;
  FishView view_;
  std::unique_ptr<TdAgentBatch> learner_;
  std::vector<float> combine_weights_;
  ValueLookahead lookahead_;
  std::vector<int32_t> feature_of_cell_;
  std::vector<int32_t> cell_, next_cell_, feature_, next_feature_, action_;
  std::vector<uint64_t> seed_;
  std::vector<uint32_t> trial_, step_;
  std::vector<uint8_t> pending_reset_;
  std::vector<TdTransition> kind_;
  std::vector<int32_t> errors_, lengths_;
  std::vector<uint8_t> reached_;
  int64_t finished_ = 0;
};

// One learner of the comparison.
struct FishMethod {
  std::string name;
  TdConfig td;
};

// The report's four methods: nexting (gammas 0, 0.2, 0.5, 0.8, 0.9, 0.975, lambda 0.9) and
// single-timescale TD(0), TD(1), TD(0.9) at gamma 0.8; alpha 0.1 for all.
std::vector<FishMethod> seed_fish_methods();

struct FishExperimentConfig {
  std::vector<FishMethod> methods = seed_fish_methods();
  int32_t trials = 5;
  int64_t repeats = 6;  // fish per (method, start state); they differ by seed only
  uint64_t seed = 1;
  ValueCombine combine = ValueCombine::Mean;
  ValueLookahead lookahead = ValueLookahead::Step;
  float init_noise = 0.0f;
  nlohmann::json env_config = nlohmann::json::object();
  ParallelConfig parallel;
};

// Per method, per trial, over all fish (start states x repeats).
struct FishTrialSummary {
  std::string method;
  int32_t trial = 0;  // 1-based
  int64_t num_fish = 0;
  double mean_errors = 0, std_errors = 0, mean_length = 0, reached_goal = 0;
};

struct FishExperimentResult {
  std::vector<FishTrialSummary> summary;  // method-major, trial-minor
  std::vector<int32_t> start_cells;
};

// Runs every method from every start state of the map, one FishSchool of `repeats` fish each.
// Fish seeds: seed + start_index * repeats + i, the same across methods (common random numbers).
FishExperimentResult run_fish_experiment(const FishExperimentConfig& config);

}  // namespace shoal
