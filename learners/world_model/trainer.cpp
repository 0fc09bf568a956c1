#include "learners/world_model/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
    stats.images += workspaces_[c].enc.n;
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

namespace {

// The config keys that do not change what is trained (how it is run, logged and checked).
bool run_control(const std::string& key) {
  static const char* const kKeys[] = {
      "threads", "time_budget_s", "eval_games", "eval_every_rounds", "checkpoint_every_rounds",
      "log",     "checkpoint",    "resume",     "progress",          "data_dir"};
  for (const char* k : kKeys)
    if (key == k) return true;
  return false;
}

}  // namespace

void Trainer::save_resume(const std::string& path) const {
  nn::Checkpoint ck = checkpoint();
  ck.meta["resume"] = {{"rounds", rounds_}, {"in_round", in_round_}};
  nn::add_array(ck, "adam.m", adam_.first_moment());
  nn::add_array(ck, "adam.v", adam_.second_moment());
  nn::save_checkpoint(path, ck);
}

void Trainer::replay_games(std::int64_t rounds) {
  buffer_ = GameBuffer(config_.buffer_games);
  games_made_ = 0;
  add_games(config_.initial_games);
  for (std::int64_t r = 0; r < rounds; ++r) add_games(config_.games_per_round);
}

bool Trainer::resume(const std::string& path) {
  if (!std::filesystem::exists(path)) return false;
  const nn::Checkpoint ck = nn::load_checkpoint(path);
  if (!ck.meta.contains("kind") || ck.meta["kind"] != "shoal.world_model" ||
      !ck.meta.contains("resume"))
    throw FileError(path + ": not a world-model resume file (written by Trainer::save_resume)");
  const nlohmann::json was = ck.meta.at("config"), now = config_.to_json();
  for (const auto& [key, value] : now.items())
    if (!run_control(key) && (!was.contains(key) || was[key] != value))
      throw FileError(path + ": resume file of another training setup: config key '" + key +
                      "' = " + (was.contains(key) ? was[key].dump() : std::string("(absent)")) +
                      " there, " + value.dump() + " here");
  nn::read_parameters(ck, "wm.", model_.layout(), params_, path);
  nn::read_array(ck, "adam.m", adam_.first_moment(), path);
  nn::read_array(ck, "adam.v", adam_.second_moment(), path);
  adam_.set_steps(ck.meta.at("adam_steps").get<std::int64_t>());
  samples_ = ck.meta.at("samples").get<std::int64_t>();
  batches_ = ck.meta.at("batches").get<std::int64_t>();
  rounds_ = ck.meta["resume"].at("rounds").get<std::int64_t>();
  in_round_ = ck.meta["resume"].at("in_round").get<std::int64_t>();
  replay_games(rounds_);
  if (games_made_ != ck.meta.at("games").get<std::int64_t>())
    throw FileError(path + ": resume file says " + ck.meta.at("games").dump() + " games after " +
                    std::to_string(rounds_) + " rounds; this setup makes " +
                    std::to_string(games_made_));
  resumed_samples_ = samples_;
  resumed_ = true;
  return true;
}

double Trainer::run() {
  const auto t0 = std::chrono::steady_clock::now();
  if (!resumed_ && !config_.resume_path.empty()) resume(config_.resume_path);
  std::ofstream log;
  if (!config_.log_path.empty()) {
    // A resumed run goes on with the log it had.
    log.open(config_.log_path, resumed_ ? std::ios::app : std::ios::trunc);
    if (!log) throw FileError(config_.log_path + ": cannot write the training log");
    log << nlohmann::json{{"event", resumed_ ? "resume" : "config"},
                          {"config", config_.to_json()},
                          {"samples", samples_}}
               .dump()
        << "\n";
  }
  if (!resumed_) add_games(config_.initial_games);
  SequenceBatch batch;
  LossParts window;
  double window_norm = 0;
  std::int64_t window_n = 0, window_images = 0;
  const std::int64_t samples_at_start = samples_;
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
    window_images += s.images;
    ++window_n;
    in_round_ += batch.size;
    if (batches_ % kLogEvery == 0) {
      const double el = seconds_since(t0);
      // The encoder's share of the work: it takes this many images forward and backward per
      // subsequence (the rest of the model runs once per step).
      const double images_per_subsequence =
          static_cast<double>(window_images) / static_cast<double>(window_n * config_.batch);
      const nlohmann::json line = {{"event", "train"},
                                   {"batch", batches_},
                                   {"samples", samples_},
                                   {"round", rounds_},
                                   {"games", games_made_},
                                   {"loss", window.total() / window_n},
                                   {"goal_bce", window.goal_bce / window_n},
                                   {"consistency", window.consistency / window_n},
                                   {"grad_norm", window_norm / window_n},
                                   {"lr", adam_.config().lr},
                                   {"elapsed_s", el},
                                   {"samples_per_s", (samples_ - samples_at_start) / el},
                                   {"images_per_subsequence", images_per_subsequence}};
      if (log) log << line.dump() << "\n" << std::flush;
      if (config_.progress)
        std::fprintf(
            stderr, "\r[worldmodel] %lld samples  loss %.4f (bce %.4f, cons %.4f)  %.0f/s  %.0fs ",
            static_cast<long long>(samples_), window.total() / window_n, window.goal_bce / window_n,
            window.consistency / window_n, (samples_ - samples_at_start) / el, el);
      window = {};
      window_norm = 0;
      window_n = 0;
      window_images = 0;
    }
    // End of a round: more games, and the periodic planner check and checkpoint.
    if (in_round_ >= config_.round_subsequences) {
      in_round_ = 0;
      ++rounds_;
      add_games(config_.games_per_round);
      if (config_.eval_every_rounds > 0 && config_.eval_games > 0 &&
          rounds_ % config_.eval_every_rounds == 0) {
        const PlannerEval e =
            evaluate_planner(model_, params_.data(), *eval_source_, config_.eval_games, kEvalSeed,
                             5, {config_.threads, 0});
        const nlohmann::json line = {{"event", "eval"},
                                     {"round", rounds_},
                                     {"samples", samples_},
                                     {"games", e.games},
                                     {"split", split_.name},
                                     {"success", e.success_rate()},
                                     {"mean_plan_length", e.mean_plan_length},
                                     {"elapsed_s", seconds_since(t0)}};
        if (log) log << line.dump() << "\n" << std::flush;
        if (config_.progress) std::fprintf(stderr, " planner %.3f\n", e.success_rate());
      }
      if (config_.checkpoint_every_rounds > 0 && rounds_ % config_.checkpoint_every_rounds == 0) {
        if (!config_.checkpoint_path.empty()) save(config_.checkpoint_path);
        if (!config_.resume_path.empty()) save_resume(config_.resume_path);
      }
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
