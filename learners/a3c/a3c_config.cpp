#include "learners/a3c/a3c_config.h"

#include <cmath>

#include "batch_envs/config.h"
#include "kernels/error.h"

namespace shoal::a3c {
namespace {

constexpr const char* kWhat = "a3c";

double in_range(const nlohmann::json& c, const char* key, double lo, double hi) {
  const double v = config_double(kWhat, c, key);
  if (!(v >= lo && v <= hi) || !std::isfinite(v))
    throw ConfigError(std::string(kWhat) + ": config key '" + key + "' = " + std::to_string(v) +
                      " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

}  // namespace

nlohmann::json a3c_default_config() {
  const A3cConfig d;
  return to_json(d);
}

nlohmann::json to_json(const A3cConfig& c) {
  return {{"env_id", c.env_id},
          {"env", c.env},
          {"encoder", c.encoder == Encoder::Conv ? "conv" : "mlp"},
          {"core", c.lstm ? "lstm" : "ff"},
          {"hidden", c.hidden},
          {"mlp_hidden", c.mlp_hidden},
          {"icm_hidden", c.icm_hidden},
          {"icm", c.icm},
          {"workers", c.workers},
          {"envs_per_worker", c.envs_per_worker},
          {"rollout", c.rollout},
          {"gamma", c.gamma},
          {"value_coef", c.value_coef},
          {"entropy_coef", c.entropy_coef},
          {"grad_clip", c.grad_clip},
          {"reward_clip", c.reward_clip},
          {"lr", c.lr},
          {"eta", c.eta},
          {"beta", c.beta},
          {"predictor_weight", c.predictor_weight},
          {"seed", c.seed},
          {"max_steps", c.max_steps},
          {"success_window", c.success_window},
          {"log_interval_s", c.log_interval_s}};
}

A3cConfig parse_a3c_config(const nlohmann::json& user) {
  // The env block is the env's business: take it whole, merge the rest key by key.
  nlohmann::json rest = user.is_object() ? user : nlohmann::json::object();
  nlohmann::json env = nlohmann::json::object();
  if (user.is_object() && user.contains("env")) {
    if (!user["env"].is_object())
      throw ConfigError(std::string(kWhat) + ": config key 'env' = " + user["env"].dump() +
                        " must be a JSON object (the env's config)");
    env = user["env"];
    rest.erase("env");
  }
  nlohmann::json defaults = a3c_default_config();
  defaults.erase("env");
  const nlohmann::json c = merge_config(kWhat, defaults, user.is_object() ? rest : user);

  A3cConfig a;
  a.env_id = config_string(kWhat, c, "env_id");
  a.env = env;
  const std::string enc = config_string(kWhat, c, "encoder");
  if (enc != "conv" && enc != "mlp")
    throw ConfigError(std::string(kWhat) + ": config key 'encoder' = \"" + enc +
                      "\" must be \"conv\" (pixels) or \"mlp\" (grid)");
  a.encoder = enc == "conv" ? Encoder::Conv : Encoder::Mlp;
  const std::string core = config_string(kWhat, c, "core");
  if (core != "ff" && core != "lstm")
    throw ConfigError(std::string(kWhat) + ": config key 'core' = \"" + core +
                      "\" must be \"ff\" (linear + ELU) or \"lstm\"");
  a.lstm = core == "lstm";
  a.hidden = config_int(kWhat, c, "hidden", 1, 1 << 16);
  a.mlp_hidden = config_int(kWhat, c, "mlp_hidden", 1, 1 << 16);
  a.icm_hidden = config_int(kWhat, c, "icm_hidden", 1, 1 << 16);
  a.icm = c.at("icm").get<bool>();
  a.workers = config_int(kWhat, c, "workers", 1, 256);
  a.envs_per_worker = config_int(kWhat, c, "envs_per_worker", 1, 1 << 16);
  a.rollout = config_int(kWhat, c, "rollout", 1, 1000);
  a.gamma = in_range(c, "gamma", 0, 1);
  a.value_coef = in_range(c, "value_coef", 0, 1e6);
  a.entropy_coef = in_range(c, "entropy_coef", 0, 1e6);
  a.grad_clip = in_range(c, "grad_clip", 1e-12, 1e30);
  a.reward_clip = in_range(c, "reward_clip", 1e-12, 1e30);
  a.lr = in_range(c, "lr", 0, 1);
  a.eta = in_range(c, "eta", 0, 1e6);
  a.beta = in_range(c, "beta", 0, 1);
  a.predictor_weight = in_range(c, "predictor_weight", 0, 1e6);
  a.seed = static_cast<std::uint64_t>(config_int(kWhat, c, "seed", 0, INT64_MAX));
  a.max_steps = config_int(kWhat, c, "max_steps", 0, INT64_MAX);
  a.success_window = config_int(kWhat, c, "success_window", 1, 1 << 24);
  a.log_interval_s = in_range(c, "log_interval_s", 0, 1e9);
  return a;
}

}  // namespace shoal::a3c

namespace shoal::a3c {
nlohmann::json a3c_preset(const std::string& name, const nlohmann::json& overrides) {
  nlohmann::json j;
  if (name == "conv")
    j = {{"encoder", "conv"},
         {"envs_per_worker", 32},
         {"env", {{"obs", "pixels"}, {"max_episode_steps", 500}}}};
  else if (name == "mlp")
    j = {{"encoder", "mlp"},
         {"envs_per_worker", 16},
         {"env", {{"obs", "grid"}, {"max_episode_steps", 500}}}};
  else
    throw ConfigError("a3c: preset '" + name + "' must be \"conv\" or \"mlp\"");
  if (!overrides.is_null() && !overrides.is_object())
    throw ConfigError("a3c: config must be a JSON object, got " + overrides.dump());
  if (overrides.is_object()) j.merge_patch(overrides);
  return j;
}
}  // namespace shoal::a3c
