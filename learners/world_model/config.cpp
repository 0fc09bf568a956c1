#include "learners/world_model/config.h"

#include "batch_envs/config.h"
#include "core/error.h"
#include "envs/mnist_game/env.h"
#include "learners/world_model/split.h"

namespace shoal::wm {
namespace {
constexpr const char* kWho = "worldmodel";
}

nlohmann::json WorldModelConfig::to_json() const {
  return {{"ops", ops},
          {"data_dir", data_dir},
          {"split", split},
          {"latent", latent},
          {"channels", channels},
          {"goal_hidden", goal_hidden},
          {"h_max", h_max},
          {"lambda_c", lambda_c},
          {"stop_gradient", stop_gradient},
          {"lr", lr},
          {"lr_schedule", lr_schedule},
          {"clip", clip},
          {"batch", batch},
          {"chunk", chunk},
          {"initial_games", initial_games},
          {"buffer_games", buffer_games},
          {"round_subsequences", round_subsequences},
          {"games_per_round", games_per_round},
          {"max_game_steps", max_game_steps},
          {"samples", samples},
          {"time_budget_s", time_budget_s},
          {"seed", seed},
          {"threads", threads},
          {"eval_games", eval_games},
          {"eval_every_rounds", eval_every_rounds},
          {"checkpoint_every_rounds", checkpoint_every_rounds},
          {"log", log_path},
          {"checkpoint", checkpoint_path},
          {"resume", resume_path},
          {"progress", progress}};
}

nlohmann::json default_config_json() { return WorldModelConfig{}.to_json(); }

WorldModelConfig parse_config(const nlohmann::json& user) {
  const nlohmann::json c = merge_config(kWho, default_config_json(), user);
  WorldModelConfig w;
  w.ops = config_string(kWho, c, "ops");
  parse_mnist_ops(w.ops);  // ConfigError quoting a bad op list now, not at the first game
  w.data_dir = config_string(kWho, c, "data_dir");
  w.split = config_string(kWho, c, "split");
  if (!is_split_name(w.split))
    throw ConfigError(std::string(kWho) + ": config key 'split' = \"" + w.split +
                      "\", expected \"auto\", \"t10k\", \"holdout\" or \"none\"");
  w.latent = config_int(kWho, c, "latent", 1, 4096);
  w.channels = config_int(kWho, c, "channels", 1, 1024);
  w.goal_hidden = config_int(kWho, c, "goal_hidden", 1, 8192);
  w.h_max = config_int(kWho, c, "h_max", 1, 64);
  const auto positive = [&](const char* key, bool allow_zero) {
    const double v = config_double(kWho, c, key);
    if (!(allow_zero ? v >= 0 : v > 0))
      throw ConfigError(std::string(kWho) + ": config key '" + key + "' = " + c[key].dump() +
                        " must be " + (allow_zero ? ">= 0" : "> 0"));
    return v;
  };
  w.lambda_c = positive("lambda_c", true);
  w.stop_gradient = c.at("stop_gradient").get<bool>();
  w.lr = positive("lr", false);
  w.lr_schedule = config_string(kWho, c, "lr_schedule");
  if (w.lr_schedule != "constant" && w.lr_schedule != "cosine")
    throw ConfigError(std::string(kWho) + ": config key 'lr_schedule' = \"" + w.lr_schedule +
                      "\", expected \"constant\" or \"cosine\"");
  w.clip = positive("clip", false);
  w.batch = config_int(kWho, c, "batch", 1, 1 << 20);
  w.chunk = config_int(kWho, c, "chunk", 1, 1 << 20);
  w.initial_games = config_int(kWho, c, "initial_games", 1, 1 << 24);
  w.buffer_games = config_int(kWho, c, "buffer_games", 1, 1 << 24);
  w.round_subsequences = config_int(kWho, c, "round_subsequences", 1, int64_t{1} << 40);
  w.games_per_round = config_int(kWho, c, "games_per_round", 0, 1 << 24);
  w.max_game_steps = config_int(kWho, c, "max_game_steps", 1, 1 << 24);
  w.samples = config_int(kWho, c, "samples", 0, int64_t{1} << 50);
  w.time_budget_s = positive("time_budget_s", true);
  w.seed = c.at("seed").get<std::uint64_t>();
  w.threads = static_cast<int>(config_int(kWho, c, "threads", 1, 1024));
  w.eval_games = config_int(kWho, c, "eval_games", 0, 1 << 24);
  w.eval_every_rounds = config_int(kWho, c, "eval_every_rounds", 0, 1 << 24);
  w.checkpoint_every_rounds = config_int(kWho, c, "checkpoint_every_rounds", 0, 1 << 24);
  w.log_path = config_string(kWho, c, "log");
  w.checkpoint_path = config_string(kWho, c, "checkpoint");
  w.resume_path = config_string(kWho, c, "resume");
  w.progress = c.at("progress").get<bool>();
  if (w.initial_games > w.buffer_games)
    throw ConfigError(std::string(kWho) + ": initial_games = " + std::to_string(w.initial_games) +
                      " exceeds buffer_games = " + std::to_string(w.buffer_games));
  return w;
}

}  // namespace shoal::wm
