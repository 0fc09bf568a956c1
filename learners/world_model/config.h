#pragma once
// Configuration of the world-model learner (docs/world_model.md): model sizes, loss, the author's
// data pipeline and optimizer, and run control. A JSON object merged into the defaults; unknown
// keys, wrong types and out-of-range values are ConfigErrors naming the key, the value and the
// range.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::wm {

struct WorldModelConfig {
  // Game: an MnistGame-v0 op list ("complex", "linear4", or "+1,-1,*2").
  std::string ops = "complex";
  std::string data_dir;  // MNIST location; empty = the env's default search
  // Which images are trained on and which evaluated on: "auto", "t10k", "holdout" or "none"
  // (learners/world_model/split.h).
  std::string split = "auto";
  // Model.
  std::int64_t latent = 128;
  std::int64_t channels = 32;
  std::int64_t goal_hidden = 256;
  // Loss.
  std::int64_t h_max = 4;      // sequence lengths drawn uniformly from 1..h_max
  double lambda_c = 1.0;       // weight of the state-consistency MSE
  bool stop_gradient = false;  // consistency target E(o_{t+j}) treated as a constant
  // Optimizer (author's code: Adam 1e-4, global-norm clip 40, batch 16).
  double lr = 1e-4;
  // "constant" (the author's), or "cosine": lr * (1 + cos(pi * s / samples)) / 2 for the batch
  // that starts after s subsequences, falling to 0 at the `samples` budget (scheduled_lr in
  // trainer.h). A time budget does not shorten the schedule: set `samples` to what fits.
  std::string lr_schedule = "constant";
  double clip = 40.0;
  std::int64_t batch = 16;
  std::int64_t chunk = 8;  // sequences per data-parallel chunk (results do not depend on threads)
  // Data pipeline (author's code): 200 initial random games, a buffer of 5,000, rounds of
  // 10,000 subsequences, then 10 more games.
  std::int64_t initial_games = 200;
  std::int64_t buffer_games = 5000;
  std::int64_t round_subsequences = 10000;
  std::int64_t games_per_round = 10;
  std::int64_t max_game_steps = 1000;  // a random game longer than this is cut (no goal label)
  // Run control. Training stops at `samples` subsequences or after time_budget_s (0 = none).
  std::int64_t samples = 5000000;
  double time_budget_s = 0;
  std::uint64_t seed = 1;
  int threads = 2;
  std::int64_t eval_games = 100;        // planner check logged every eval_every_rounds
  std::int64_t eval_every_rounds = 10;  // 0 = never
  std::int64_t checkpoint_every_rounds = 10;
  std::string log_path = "worldmodel_train.jsonl";
  std::string checkpoint_path = "worldmodel.ckpt";
  // A resume file ("" = none): training continues from it when it exists, and writes it every
  // checkpoint_every_rounds rounds (Trainer::run), so that an interrupted run ends with the
  // same parameters as one that was not.
  std::string resume_path;
  bool progress = true;  // a progress line on stderr

  nlohmann::json to_json() const;
};

// The defaults as JSON (the keys a user config may set).
nlohmann::json default_config_json();
// defaults ∪ user, validated. ConfigError on any bad key or value.
WorldModelConfig parse_config(const nlohmann::json& user);

}  // namespace shoal::wm
