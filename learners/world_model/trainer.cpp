#include "learners/world_model/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

#include "core/error.h"
#include "learners/world_model/evaluate.h"

namespace shoal::wm {
namespace {

constexpr std::uint64_t kEvalSeed = 1'000'000'000ull;  // planner checks: games never trained on
constexpr std::int64_t kLogEvery = 100;                // batches per JSONL line

ModelShape shape_of(const WorldModelConfig& c, std::int64_t num_actions) {
  return {num_actions, c.latent, c.channels, c.goal_hidden};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Trainer::Trainer(const WorldModelConfig& c)
    : config_(c),
      split_(load_data_split(c.data_dir, c.split)),
      source_(std::make_unique<GameSource>(c.ops, split_.train, c.max_game_steps, c.threads)),
      eval_source_(std::make_unique<GameSource>(c.ops, split_.eval, c.max_game_steps, c.threads)),
      model_(shape_of(c, source_->num_actions())),
      params_(model_.num_params()),
      adam_(model_.num_params(), nn::AdamConfig{static_cast<float>(c.lr)}),
      buffer_(c.buffer_games) {
  // The checkpoint and the log record the split actually used ("auto" resolved).
  config_.split = split_.name;
  model_.init(params_, c.seed);
  grads_.resize(params_.size());
}

void Trainer::add_games(std::int64_t count) {
  // Game g of the run gets env seed (seed << 32) + g: new games never repeat old ones.
  buffer_.add(source_->random_games(count, (config_.seed << 32) + games_made_));
  games_made_ += count;
}

BatchStats Trainer::loss_and_grad(const SequenceBatch& batch, ParamVector& grads) {
  const std::int64_t chunk = config_.chunk;
  const std::int64_t chunks = (batch.size + chunk - 1) / chunk;
  if (static_cast<std::int64_t>(workspaces_.size()) < chunks) {
    workspaces_.resize(chunks);
    chunk_grads_.resize(chunks, ParamVector(params_.size()));
    chunk_loss_.resize(chunks);
  }
  const std::int64_t valid = batch.valid_steps();
  const float norm = valid > 0 ? 1.0f / static_cast<float>(valid) : 0.0f;
  const LossOptions opt{static_cast<float>(config_.lambda_c), config_.stop_gradient};
  // One task per chunk; each chunk writes only its own gradient array.
  parallel_for(chunks, {config_.threads, 1}, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t c = begin; c < end; ++c) {
      std::fill(chunk_grads_[c].begin(), chunk_grads_[c].end(), 0.0f);
      chunk_loss_[c] = model_.sequence_loss(params_.data(), source_->pool().pixels.data(), batch,
                                            c * chunk, std::min(batch.size, (c + 1) * chunk), norm,
                                            opt, chunk_grads_[c].data(), workspaces_[c]);
    }
  });
  // Summed in chunk order: the same bits for any thread count.
  grads.assign(params_.size(), 0.0f);
  BatchStats stats;
  for (std::int64_t c = 0; c < chunks; ++c) {
    const float* g = chunk_grads_[c].data();
    for (std::size_t i = 0; i < grads.size(); ++i) grads[i] += g[i];
    stats.loss.goal_bce += chunk_loss_[c].goal_bce;
    stats.loss.consistency += chunk_loss_[c].consistency;
  }
  return stats;
}

double scheduled_lr(const WorldModelConfig& c, std::int64_t samples_done) {
  if (c.lr_schedule != "cosine" || c.samples <= 0) return c.lr;
  const double progress = std::min(1.0, static_cast<double>(samples_done) / c.samples);
  return c.lr * 0.5 * (1.0 + std::cos(std::numbers::pi * progress));
}

BatchStats Trainer::train_batch(const SequenceBatch& batch) {
  BatchStats stats = loss_and_grad(batch, grads_);
  stats.grad_norm = nn::clip_global_norm(grads_, static_cast<float>(config_.clip));
  adam_.set_lr(static_cast<float>(scheduled_lr(config_, samples_)));
  adam_.step(params_, grads_);
  samples_ += batch.size;
  ++batches_;
  return stats;
}

nn::Checkpoint Trainer::checkpoint() const {
  nn::Checkpoint ck;
  ck.meta = {{"kind", "shoal.world_model"},
             {"config", config_.to_json()},
             {"num_actions", model_.shape().num_actions},
             {"samples", samples_},
             {"batches", batches_},
             {"games", games_made_},
             {"adam_steps", adam_.steps()}};
  nn::add_parameters(ck, "wm.", model_.layout(), params_);
  return ck;
}

void Trainer::save(const std::string& path) const { nn::save_checkpoint(path, checkpoint()); }

double Trainer::run() {
  const auto t0 = std::chrono::steady_clock::now();
  std::ofstream log;
  if (!config_.log_path.empty()) {
    log.open(config_.log_path);
    if (!log) throw FileError(config_.log_path + ": cannot write the training log");
    log << nlohmann::json{{"event", "config"}, {"config", config_.to_json()}}.dump() << "\n";
  }
  add_games(config_.initial_games);
  SequenceBatch batch;
  LossParts window;
  double window_norm = 0;
  std::int64_t window_n = 0, round = 0, in_round = 0;
  const auto out_of_time = [&] {
    return config_.time_budget_s > 0 && seconds_since(t0) >= config_.time_budget_s;
  };
  while (samples_ < config_.samples && !out_of_time()) {
    buffer_.sample(config_.batch, config_.h_max, config_.seed, static_cast<std::uint32_t>(batches_),
                   batch);
    const BatchStats s = train_batch(batch);
    window.goal_bce += s.loss.goal_bce;
    window.consistency += s.loss.consistency;
    window_norm += s.grad_norm;
    ++window_n;
    in_round += batch.size;
    if (batches_ % kLogEvery == 0) {
      const double el = seconds_since(t0);
      const nlohmann::json line = {{"event", "train"},
                                   {"batch", batches_},
                                   {"samples", samples_},
                                   {"round", round},
                                   {"games", games_made_},
                                   {"loss", window.total() / window_n},
                                   {"goal_bce", window.goal_bce / window_n},
                                   {"consistency", window.consistency / window_n},
                                   {"grad_norm", window_norm / window_n},
                                   {"lr", adam_.config().lr},
                                   {"elapsed_s", el},
                                   {"samples_per_s", samples_ / el}};
      if (log) log << line.dump() << "\n" << std::flush;
      if (config_.progress)
        std::fprintf(stderr,
                     "\r[worldmodel] %lld samples  loss %.4f (bce %.4f, cons %.4f)  %.0f/s  %.0fs ",
                     static_cast<long long>(samples_), window.total() / window_n,
                     window.goal_bce / window_n, window.consistency / window_n, samples_ / el, el);
      window = {};
      window_norm = 0;
      window_n = 0;
    }
    // End of a round: more games, and the periodic planner check and checkpoint.
    if (in_round >= config_.round_subsequences) {
      in_round = 0;
      ++round;
      add_games(config_.games_per_round);
      if (config_.eval_every_rounds > 0 && config_.eval_games > 0 &&
          round % config_.eval_every_rounds == 0) {
        const PlannerEval e =
            evaluate_planner(model_, params_.data(), *eval_source_, config_.eval_games, kEvalSeed,
                             5, {config_.threads, 0});
        const nlohmann::json line = {{"event", "eval"},
                                     {"round", round},
                                     {"samples", samples_},
                                     {"games", e.games},
                                     {"split", split_.name},
                                     {"success", e.success_rate()},
                                     {"mean_plan_length", e.mean_plan_length},
                                     {"elapsed_s", seconds_since(t0)}};
        if (log) log << line.dump() << "\n" << std::flush;
        if (config_.progress) std::fprintf(stderr, " planner %.3f\n", e.success_rate());
      }
      if (config_.checkpoint_every_rounds > 0 && round % config_.checkpoint_every_rounds == 0 &&
          !config_.checkpoint_path.empty())
        save(config_.checkpoint_path);
    }
  }
  const double seconds = seconds_since(t0);
  if (!config_.checkpoint_path.empty()) save(config_.checkpoint_path);
  if (log)
    log << nlohmann::json{{"event", "done"},
                          {"samples", samples_},
                          {"batches", batches_},
                          {"games", games_made_},
                          {"seconds", seconds}}
               .dump()
        << "\n";
  if (config_.progress) std::fprintf(stderr, "\n");
  return seconds;
}

LoadedModel load_world_model(const std::string& path) {
  const nn::Checkpoint ck = nn::load_checkpoint(path);
  if (!ck.meta.contains("kind") || ck.meta["kind"] != "shoal.world_model")
    throw FileError(path + ": not a world-model checkpoint (meta kind is " +
                    (ck.meta.contains("kind") ? ck.meta["kind"].dump() : std::string("missing")) +
                    ")");
  LoadedModel m;
  m.meta = ck.meta;
  try {
    nlohmann::json config = ck.meta.at("config");
    if (config.is_object() && !config.contains("split")) config["split"] = "none";
    m.config = parse_config(config);
  } catch (const ConfigError& e) {
    throw FileError(path + ": bad config in checkpoint: " + e.what());
  }
  m.model = std::make_unique<WorldModel>(
      shape_of(m.config, ck.meta.at("num_actions").get<std::int64_t>()));
  m.params.resize(m.model->num_params());
  nn::read_parameters(ck, "wm.", m.model->layout(), m.params, path);
  return m;
}

}  // namespace shoal::wm
