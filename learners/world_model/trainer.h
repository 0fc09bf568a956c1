#pragma once
// Training of the world model with the author's pipeline (docs/world_model.md): initial random
// games, a replay buffer of games, rounds of subsequence batches (Adam, global-norm clipping), then
// more games. Each batch is split into fixed chunks of sequences whose gradients are computed in
// parallel and summed in chunk order, so training is bit-identical for any thread count.
// Progress goes to a JSONL log (one object per logged batch, plus evaluations) and stderr.

#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "learners/nn/checkpoint.h"
#include "learners/nn/optimizers.h"
#include "learners/world_model/config.h"
#include "learners/world_model/games.h"
#include "learners/world_model/model.h"
#include "learners/world_model/split.h"

namespace shoal::wm {

struct BatchStats {
  LossParts loss;
  float grad_norm = 0;
  std::int64_t images = 0;  // images the encoder took (forward and backward) for the batch
};

// The learning rate of the batch that starts after `samples_done` subsequences (the config's
// lr_schedule).
double scheduled_lr(const WorldModelConfig& c, std::int64_t samples_done);

class Trainer {
 public:
  explicit Trainer(const WorldModelConfig& config);

  const WorldModelConfig& config() const { return config_; }
  const WorldModel& model() const { return model_; }
  std::span<const float> params() const { return params_; }
  std::span<float> mutable_params() { return params_; }
  // Games over the trained-on images, and over the evaluation images of the data split (the
  // same pool for split "none"). config().split holds the resolved split name.
  GameSource& source() { return *source_; }
  GameSource& eval_source() { return *eval_source_; }
  const DataSplit& split() const { return split_; }
  const GameBuffer& buffer() const { return buffer_; }
  std::int64_t samples() const { return samples_; }

  // Loss and gradient of a whole batch (chunks in parallel), without updating.
  BatchStats loss_and_grad(const SequenceBatch& batch, ParamVector& grads);
  // One optimizer step on one batch.
  BatchStats train_batch(const SequenceBatch& batch);
  // Runs the pipeline until config.samples or config.time_budget_s; writes the log and the
  // checkpoint. Returns the training wall time in seconds.
  double run();

  nn::Checkpoint checkpoint() const;
  void save(const std::string& path) const;

  // Training state as data: checkpoint() plus Adam's moments and step count and the data
  // pipeline's position (rounds done, subsequences into the current one). Games are a pure
  // function of the seed and their index, so the replay buffer is rebuilt, not stored.
  void save_resume(const std::string& path) const;
  // Continues from a file save_resume wrote, before run(); false (nothing changed) when the
  // file does not exist. A file of another training setup (any config key but run control:
  // threads, budgets, logging, checkpoint paths, evaluations) or a corrupted one is a FileError
  // naming the path and, for a setup, the key. run() then trains on to the budget, and the
  // parameters end bit for bit as those of an uninterrupted run.
  bool resume(const std::string& path);
  bool resumed() const { return resumed_; }
  // Subsequences trained before this process resumed (0 when it did not).
  std::int64_t resumed_samples() const { return resumed_samples_; }
  std::int64_t rounds() const { return rounds_; }

 private:
  void add_games(std::int64_t count);
  // The replay buffer and game count after `rounds` rounds, made again from the seed.
  void replay_games(std::int64_t rounds);

  WorldModelConfig config_;
  DataSplit split_;
  std::unique_ptr<GameSource> source_, eval_source_;
  WorldModel model_;
  ParamVector params_;
  nn::Adam adam_;
  GameBuffer buffer_;
  std::vector<LossWorkspace> workspaces_;
  std::vector<ParamVector> chunk_grads_;
  std::vector<LossParts> chunk_loss_;
  ParamVector grads_;
  std::int64_t samples_ = 0, batches_ = 0, games_made_ = 0;
  std::int64_t rounds_ = 0, in_round_ = 0;  // rounds done; subsequences into the current one
  std::int64_t resumed_samples_ = 0;
  bool resumed_ = false;
};

// A model restored from a checkpoint written by Trainer::save. A checkpoint from before the
// data split has no "split" in its config and loads as "none": it trained on every image.
struct LoadedModel {
  WorldModelConfig config;
  std::unique_ptr<WorldModel> model;
  ParamVector params;
  nlohmann::json meta;
};
// FileError naming the path (missing, corrupted, or not a world-model checkpoint).
LoadedModel load_world_model(const std::string& path);

}  // namespace shoal::wm
