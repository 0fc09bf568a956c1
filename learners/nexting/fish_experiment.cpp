#include "learners/nexting/fish_experiment.h"

#include <algorithm>
#include <cmath>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/fish_maze/env.h"
#include "io/text_file.h"

namespace shoal {

FishSchool::FishSchool(const Options& o)
    : num_fish_(o.num_fish), trials_(o.trials), parallel_(o.parallel), lookahead_(o.lookahead) {
  if (o.num_fish < 1)
    throw ConfigError("FishSchool: num_fish = " + std::to_string(o.num_fish) + " must be >= 1");
  if (o.trials < 0)
    throw ConfigError("FishSchool: trials = " + std::to_string(o.trials) + " must be >= 0");

  // The env, with the start states narrowed to one if asked; the fish's view of the maze from
  // the same map file and config.
  MakeOptions env_options;
  env_options.num_envs = num_fish_;
  env_options.autoreset = AutoresetMode::NextStep;
  env_options.config = o.env_config.is_null() ? nlohmann::json::object() : o.env_config;
  if (o.start_cell >= 0) env_options.config["start_cells"] = {o.start_cell};
  env_options.parallel = parallel_;
  env_ = make_env("FishMaze-v0", env_options);
  const nlohmann::json& config = env_->spec().config;
  const MazeMap map = load_maze_map(find_map_file(config["map"].get<std::string>()));
  view_ = fish_view(map, config);

  // One tabular learner per fish: one-hot over the open cells.
  feature_of_cell_.assign(map.num_cells(), -1);
  int32_t open_cells = 0;
  for (int32_t c = 0; c < map.num_cells(); ++c)
    if (map.cells[c] != MazeCell::Wall) feature_of_cell_[c] = open_cells++;
  TdConfig td = o.td;
  td.num_features = open_cells;
  td.num_active = 1;
  learner_ = std::make_unique<TdAgentBatch>(td, num_fish_);
  if (!(o.init_noise >= 0.0f))
    throw ConfigError("FishSchool: init_noise = " + std::to_string(o.init_noise) + " must be >= 0");
  if (o.init_noise > 0.0f) {
    // Each fish's starting values come from its own stream, so they do not depend on the batch.
    for (int64_t i = 0; i < num_fish_; ++i) {
      CounterRng rng(o.seed + static_cast<uint64_t>(i), 0xFFFFFFFFu, 0, RngStream::Policy);
      for (float& w : learner_->weights(i)) w = o.init_noise * (2.0f * rng.uniform_float() - 1.0f);
    }
  }
  combine_weights_ = combine_weights(td.gammas, o.combine);

  // Per-fish bookkeeping of the driver.
  const auto n = static_cast<std::size_t>(num_fish_);
  cell_.resize(n);
  next_cell_.resize(n);
  feature_.resize(n);
  next_feature_.resize(n);
  action_.resize(n);
  seed_.resize(n);
  trial_.assign(n, 0);
  step_.assign(n, 0);
  pending_reset_.assign(n, 0);
  kind_.assign(n, TdTransition::Skip);
  errors_.assign(n * trials_, 0);
  lengths_.assign(n * trials_, 0);
  reached_.assign(n * trials_, 0);
  for (std::size_t i = 0; i < n; ++i) seed_[i] = o.seed + i;
  env_->reset(o.seed);
  const auto obs = env_->observation<int32_t>();
  std::copy(obs.begin(), obs.end(), cell_.begin());
  for (std::size_t i = 0; i < n; ++i) feature_[i] = feature_of_cell_[cell_[i]];
}

FishSchool::~FishSchool() = default;

void FishSchool::step() {
  // Greedy actions from the current values, then the env step.
  fish_greedy_actions(view_, *learner_, combine_weights_, feature_of_cell_, cell_, seed_, trial_,
                      step_, action_, lookahead_, parallel_);
  env_->step(action_);
  const auto obs = env_->observation<int32_t>();
  const auto reward = env_->reward();
  const auto terminated = env_->terminated();
  const auto truncated = env_->truncated();
  const auto errors = env_->info("errors");
  const auto length = env_->episode_length();

  // What each fish's step was: a reset step (no transition), a move inside a trial, or the end
  // of a trial, whose statistics are read now (the reset step clears them).
  parallel_for(num_fish_, parallel_, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      next_cell_[i] = obs[i];
      next_feature_[i] = feature_of_cell_[obs[i]];
      const bool recording = trials_ > 0;
      if ((recording && trial_[i] >= static_cast<uint32_t>(trials_)) || pending_reset_[i]) {
        kind_[i] = TdTransition::Skip;
        pending_reset_[i] = 0;
        step_[i] = 0;
        continue;
      }
      ++step_[i];
      kind_[i] = terminated[i]  ? TdTransition::Terminal
                 : truncated[i] ? TdTransition::Truncated
                                : TdTransition::Continue;
      if (kind_[i] != TdTransition::Continue) {
        if (recording) {
          const int64_t k = i * trials_ + trial_[i];
          errors_[k] = errors[i];
          lengths_[k] = length[i];
          reached_[k] = terminated[i];
        }
        ++trial_[i];
        pending_reset_[i] = 1;
      }
    }
  });

  // One TD update per fish, then the next cells become the current ones.
  learner_->update(feature_, reward, next_feature_, kind_, parallel_);
  cell_.swap(next_cell_);
  feature_.swap(next_feature_);
  finished_ = 0;
  if (trials_ > 0)
    for (uint32_t t : trial_) finished_ += t >= static_cast<uint32_t>(trials_);
}

std::vector<FishMethod> seed_fish_methods() {
  auto single = [](float lambda) {
    TdConfig c;
    c.gammas = {0.8f};
    c.lambda = lambda;
    c.alpha = 0.1f;
    return c;
  };
  TdConfig nexting;
  nexting.gammas = {0.0f, 0.2f, 0.5f, 0.8f, 0.9f, 0.975f};
  nexting.lambda = 0.9f;
  nexting.alpha = 0.1f;
  return {{"nexting", nexting},
          {"TD(0)", single(0.0f)},
          {"TD(1)", single(1.0f)},
          {"TD(lambda)", single(0.9f)}};
}

FishExperimentResult run_fish_experiment(const FishExperimentConfig& c) {
  FishExperimentResult result;
  {
    EnvSpec spec = fish_maze_spec(c.env_config);
    const MazeMap map = load_maze_map(find_map_file(spec.config["map"].get<std::string>()));
    result.start_cells = map.cells_of(MazeCell::Start);
  }
  for (const auto& method : c.methods) {
    // errors/lengths/goal of every fish of this method, (fish x trials).
    std::vector<int32_t> errors, lengths;
    std::vector<uint8_t> reached;
    for (std::size_t s = 0; s < result.start_cells.size(); ++s) {
      FishSchool::Options o;
      o.td = method.td;
      o.num_fish = c.repeats;
      o.start_cell = result.start_cells[s];
      o.seed = c.seed + s * static_cast<uint64_t>(c.repeats);
      o.trials = c.trials;
      o.combine = c.combine;
      o.lookahead = c.lookahead;
      o.init_noise = c.init_noise;
      o.env_config = c.env_config;
      o.parallel = c.parallel;
      FishSchool school(o);
      while (!school.done()) school.step();
      errors.insert(errors.end(), school.errors().begin(), school.errors().end());
      lengths.insert(lengths.end(), school.lengths().begin(), school.lengths().end());
      reached.insert(reached.end(), school.reached_goal().begin(), school.reached_goal().end());
    }

    // Mean and sample standard deviation over fish, trial by trial.
    const int64_t fish = static_cast<int64_t>(errors.size()) / c.trials;
    for (int32_t t = 0; t < c.trials; ++t) {
      FishTrialSummary row;
      row.method = method.name;
      row.trial = t + 1;
      row.num_fish = fish;
      double sum = 0, sum_sq = 0, len = 0, goal = 0;
      for (int64_t f = 0; f < fish; ++f) {
        const double e = errors[f * c.trials + t];
        sum += e;
        sum_sq += e * e;
        len += lengths[f * c.trials + t];
        goal += reached[f * c.trials + t];
      }
      row.mean_errors = sum / fish;
      row.std_errors =
          fish > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / fish) / (fish - 1))) : 0.0;
      row.mean_length = len / fish;
      row.reached_goal = goal / fish;
      result.summary.push_back(row);
    }
  }
  return result;
}

}  // namespace shoal
