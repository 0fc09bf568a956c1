#include "learners/a3c/a3c_config.h"

#include <cmath>

#include "batch_envs/config.h"
#include "core/error.h"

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
          {"view", c.egocentric ? "egocentric" : "map"},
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
          {"clip", c.clip == Clip::Joint ? "joint" : "separate"},
          {"loss_scale", c.loss_scale},
          {"cut_at_episode_end", c.cut_at_episode_end},
          {"reward_clip", c.reward_clip},
          {"lr", c.lr},
          {"eta", c.eta},
          {"beta", c.beta},
          {"predictor_weight", c.predictor_weight},
          {"seed", c.seed},
          {"max_steps", c.max_steps},
          {"success_window", c.success_window},
          {"log_interval_s", c.log_interval_s},
          {"eval_action_repeat", c.eval_action_repeat},
          {"eval_max_episode_steps", c.eval_max_episode_steps},
          {"eval_stack_every", c.eval_stack_every}};
}

A3cConfig parse_a3c_config(const nlohmann::json& user) {
  // A preset named in the config sits under the config's other keys.
  if (user.is_object() && user.contains("preset")) return parse_a3c_config(a3c_preset("", user));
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
  const std::string view = config_string(kWhat, c, "view");
  if (view != "map" && view != "egocentric")
    throw ConfigError(std::string(kWhat) + ": config key 'view' = \"" + view +
                      "\" must be \"map\" (the whole symbolic map) or \"egocentric\" (re-centred "
                      "on the player)");
  a.egocentric = view == "egocentric";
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
  const std::string clip = config_string(kWhat, c, "clip");
  if (clip != "joint" && clip != "separate")
    throw ConfigError(std::string(kWhat) + ": config key 'clip' = \"" + clip +
                      "\" must be \"separate\" (policy and ICM each to grad_clip) or \"joint\"");
  a.clip = clip == "joint" ? Clip::Joint : Clip::Separate;
  a.loss_scale = in_range(c, "loss_scale", 1e-6, 1e6);
  a.cut_at_episode_end = c.at("cut_at_episode_end").get<bool>();
  a.reward_clip = in_range(c, "reward_clip", 1e-12, 1e30);
  a.lr = in_range(c, "lr", 0, 1);
  a.eta = in_range(c, "eta", 0, 1e6);
  a.beta = in_range(c, "beta", 0, 1);
  a.predictor_weight = in_range(c, "predictor_weight", 0, 1e6);
  a.seed = static_cast<std::uint64_t>(config_int(kWhat, c, "seed", 0, INT64_MAX));
  a.max_steps = config_int(kWhat, c, "max_steps", 0, INT64_MAX);
  a.success_window = config_int(kWhat, c, "success_window", 1, 1 << 24);
  a.log_interval_s = in_range(c, "log_interval_s", 0, 1e9);
  a.eval_action_repeat = config_int(kWhat, c, "eval_action_repeat", 0, 64);
  a.eval_max_episode_steps = config_int(kWhat, c, "eval_max_episode_steps", 0, 1 << 30);
  a.eval_stack_every = config_int(kWhat, c, "eval_stack_every", 1, 64);
  // A rollout cut at an episode end is one env's: the others of a batch would be cut too.
  if (a.cut_at_episode_end && a.envs_per_worker != 1)
    throw ConfigError(std::string(kWhat) + ": config key 'cut_at_episode_end' = true needs " +
                      "'envs_per_worker' = 1; it is " + std::to_string(a.envs_per_worker));
  return a;
}

}  // namespace shoal::a3c

namespace shoal::a3c {
namespace {

// Network and observation presets, each with the batched schedule it was tuned with.
nlohmann::json network_preset(const std::string& name) {
  if (name == "conv")
    return {{"encoder", "conv"},
            {"envs_per_worker", 32},
            {"env", {{"obs", "pixels"}, {"max_episode_steps", 500}}}};
  // "conv" through the player camera (envs/monster_kong/camera.h): the frame follows the player,
  // as "egocentric" does for the symbolic map (docs/generalization.md). The same 42 x 42 input
  // (and network) as "conv", so that only the view differs: 11 px a sample over the window's
  // 460 px, against 5.5 over the 230-px screen; a 15-px cell still covers at least one.
  if (name == "camera")
    return {
        {"encoder", "conv"},
        {"envs_per_worker", 32},
        {"env",
         {{"obs", "pixels"}, {"camera", "player"}, {"obs_size", 42}, {"max_episode_steps", 500}}}};
  if (name == "mlp")
    return {{"encoder", "mlp"},
            {"envs_per_worker", 16},
            {"env", {{"obs", "grid"}, {"max_episode_steps", 500}}}};
  if (name == "symbolic")
    return {{"encoder", "mlp"},
            {"envs_per_worker", 16},
            {"env", {{"obs", "symbolic"}, {"max_episode_steps", 500}}}};
  // "symbolic" seen from the player (docs/generalization.md).
  if (name == "egocentric")
    return {{"encoder", "mlp"},
            {"view", "egocentric"},
            {"envs_per_worker", 16},
            {"env", {{"obs", "symbolic"}, {"max_episode_steps", 500}}}};
  return nullptr;
}

// Schedule presets. "reference" is the reference A3C-ICM's (Pathak et al. 2017, noreward-rl, as
// the curriculum paper ran it): 16 asynchronous workers of one env, an Adam per worker, an update
// after every rollout of at most 20 steps (cut at an episode end), both losses x 20, the policy and
// ICM gradients clipped to norm 40 each. "fast" batches 8 envs per worker on 2 workers and
// raises the learning rate to make up for 8x fewer updates (docs/a3c.md).
nlohmann::json schedule_preset(const std::string& name) {
  if (name == "reference")
    return {{"workers", 16},
            {"envs_per_worker", 1},
            {"rollout", 20},
            {"lr", 1e-4},
            {"grad_clip", 40},
            {"clip", "separate"},
            {"loss_scale", 20},
            {"cut_at_episode_end", true},
            {"env", {{"action_repeat", 4}, {"max_episode_steps", 500}}}};
  if (name == "fast")
    return {{"workers", 2},
            {"envs_per_worker", 8},
            {"rollout", 20},
            {"lr", 4e-4},
            {"grad_clip", 40},
            {"clip", "separate"},
            {"loss_scale", 20},
            {"cut_at_episode_end", false},
            {"env", {{"action_repeat", 4}, {"max_episode_steps", 500}}}};
  // "sync" is "fast" on one worker: the same 8 envs per update and updates per agent step, no
  // Hogwild staleness, and a run that is a pure function of its seed (the seed-scale sweeps run
  // two of them side by side, one per core; docs/a3c.md).
  if (name == "sync") {
    nlohmann::json j = schedule_preset("fast");
    j["workers"] = 1;
    return j;
  }
  return nullptr;
}

// Splits "a,b" and appends the names of a "preset" value (string or list of strings).
void add_names(const nlohmann::json& v, std::vector<std::string>& out) {
  if (v.is_array()) {
    for (const auto& e : v) add_names(e, out);
    return;
  }
  if (!v.is_string())
    throw ConfigError("a3c: config key 'preset' = " + v.dump() +
                      " must be a preset name, a ','-joined list of names or a JSON list");
  std::string s = v.get<std::string>();
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
}

}  // namespace

nlohmann::json a3c_preset(const std::string& names, const nlohmann::json& overrides) {
  if (!overrides.is_null() && !overrides.is_object())
    throw ConfigError("a3c: config must be a JSON object, got " + overrides.dump());
  std::vector<std::string> list;
  add_names(names, list);
  nlohmann::json rest = overrides.is_object() ? overrides : nlohmann::json::object();
  if (rest.contains("preset")) {
    add_names(rest["preset"], list);
    rest.erase("preset");
  }
  // Network presets first, then schedules: a schedule's envs per worker wins. The small
  // networks' default schedule is "fast": with 5 seeds on a ladder map it reached the 80% mark
  // in fewer agent steps than "reference" and 5x fewer seconds (docs/a3c.md, "Schedules").
  nlohmann::json j = nlohmann::json::object();
  bool small_network = false, schedule_named = false;
  for (const auto& n : list)
    if (!network_preset(n).is_null()) {
      j.merge_patch(network_preset(n));
      small_network = small_network || (n != "conv" && n != "camera");
    } else {
      schedule_named = true;
    }
  if (small_network && !schedule_named) list.push_back("fast");
  for (const auto& n : list) {
    if (!network_preset(n).is_null()) continue;
    const nlohmann::json s = schedule_preset(n);
    if (s.is_null())
      throw ConfigError(
          "a3c: preset '" + n +
          "' must be one of \"conv\", \"camera\", \"mlp\", \"symbolic\", \"egocentric\" (network) "
          "or \"reference\", \"fast\", \"sync\" (schedule)");
    j.merge_patch(s);
  }
  j.merge_patch(rest);
  return j;
}
}  // namespace shoal::a3c
