#pragma once
// The configuration of an A3C (+ ICM) training run: env, network, workers and every
// hyper-parameter of SPEC §3.2, as one JSON object merged into the defaults below (unknown keys
// and wrongly typed values are ConfigErrors naming the key, as for env configs).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::a3c {

enum class Encoder { Conv, Mlp };  // 4 x conv 32 3x3/2 on pixels | one dense layer on grid

struct A3cConfig {
  // Env: registry id and the env's own config (merged by the env; MonsterKong-v0 here).
  std::string env_id = "MonsterKong-v0";
  nlohmann::json env = nlohmann::json::object();
  // Network.
  Encoder encoder = Encoder::Conv;
  bool lstm = false;              // policy core: LSTM (reference) or linear + ELU (frame stack)
  std::int64_t hidden = 256;      // policy core width
  std::int64_t mlp_hidden = 256;  // Mlp encoder width (its feature size)
  std::int64_t icm_hidden = 256;  // inverse and forward model widths
  bool icm = true;
  // Workers.
  std::int64_t workers = 2;
  std::int64_t envs_per_worker = 16;
  std::int64_t rollout = 20;  // steps per update (n of the n-step returns)
  // A3C loss and optimizer.
  double gamma = 0.99;
  double value_coef = 0.5;
  double entropy_coef = 0.01;
  double grad_clip = 40;
  double reward_clip = 1;
  double lr = 1e-4;
  // ICM.
  double eta = 0.01;
  double beta = 0.2;
  double predictor_weight = 10;
  // Run.
  std::uint64_t seed = 1;
  std::int64_t max_steps = 100000;    // agent steps over all workers
  std::int64_t success_window = 100;  // episodes in the running success average
  double log_interval_s = 1.0;        // JSONL record and progress line period
};

// The defaults as JSON (the list of keys a config may set).
nlohmann::json a3c_default_config();
// defaults ∪ user -> A3cConfig. ConfigError names an unknown key, a wrong type or a value out of
// range.
A3cConfig parse_a3c_config(const nlohmann::json& user);
// The config back as JSON (for checkpoints and logs).
nlohmann::json to_json(const A3cConfig& c);

}  // namespace shoal::a3c

namespace shoal::a3c {
// Named starting points: "conv" (SPEC network on 42x42x4 pixels) and "mlp" (grid observations),
// both with the seed's 500-step episode cap. `overrides` is merged on top (RFC 7386 merge patch,
// so "env" keys merge one by one).
nlohmann::json a3c_preset(const std::string& name, const nlohmann::json& overrides);
}  // namespace shoal::a3c
