#pragma once
// The configuration of an A3C (+ ICM) training run: env, network, workers and every
// hyper-parameter of docs/a3c.md, as one JSON object merged into the defaults below (unknown keys
// and wrongly typed values are ConfigErrors naming the key, as for env configs).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::a3c {

enum class Encoder { Conv, Mlp };     // 4 x conv 32 3x3/2 on pixels | one dense layer on grid
enum class Clip { Joint, Separate };  // one global norm | policy and ICM each on their own

struct A3cConfig {
  // Env: registry id and the env's own config (merged by the env; MonsterKong-v0 here).
  std::string env_id = "MonsterKong-v0";
  nlohmann::json env = nlohmann::json::object();
  // Network.
  Encoder encoder = Encoder::Conv;
  // Mlp on the symbolic observation: the whole map (false) or the map re-centred on the player
  // (config "view": "egocentric"; egocentric_features in networks.h).
  bool egocentric = false;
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
  Clip clip = Clip::Separate;  // the reference clips the policy and ICM gradients separately
  // Both losses are means over the rollout's samples times loss_scale (the reference: 20, its
  // rollout length, so that a full rollout's gradient is the sum over its steps).
  double loss_scale = 1;
  // End a rollout at an episode end, as the reference's runner does (needs one env per worker).
  bool cut_at_episode_end = false;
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
  // Evaluation protocol (evaluate_policy): the seed acts with action repeat 1 at inference and
  // caps an episode at 500 actions. 0 = the training env's value.
  std::int64_t eval_action_repeat = 1;
  std::int64_t eval_max_episode_steps = 500;
  // Frame-stack observations only: the evaluation's stack shows every k-th agent step's frame
  // instead of the last frame_stack ones (learners/a3c/stride_stack.h). 4 at action repeat 1
  // shows a policy trained at repeat 4 the frames it was trained on, while it acts every frame.
  std::int64_t eval_stack_every = 1;
};

// The defaults as JSON (the list of keys a config may set).
nlohmann::json a3c_default_config();
// defaults ∪ user -> A3cConfig. ConfigError names an unknown key, a wrong type or a value out of
// range. A "preset" key (a name or a list of names, see a3c_preset) is expanded first, under the
// user's other keys.
A3cConfig parse_a3c_config(const nlohmann::json& user);
// The config back as JSON (for checkpoints and logs).
nlohmann::json to_json(const A3cConfig& c);

}  // namespace shoal::a3c

namespace shoal::a3c {
// Named starting points, in two families (docs/a3c.md). Network and observation: "conv" (the
// conv network on 42x42x4 pixels), "mlp" (grid observations), "symbolic" (the Markov symbolic
// observation), each with the curriculum paper's 500-action episode cap. Schedule: "reference"
// (the reference A3C-ICM's: 16 workers x 1 env, rollout 20 cut at episode ends, lr 1e-4, loss x
// 20, separate clipping), "fast" (2 workers x 8 envs, lr 4e-4), which "mlp" and "symbolic"
// get when no schedule is named, and "sync" (fast on one worker: deterministic); "conv" alone
// keeps its 32 envs per worker.
// `names` is one name or several joined by ',' ("symbolic,reference"); network presets are
// applied before schedule presets whatever the order. `overrides` is merged on top (RFC 7386
// merge patch, so "env" keys merge one by one); its own "preset" key (a name, a ','-joined list
// or a JSON list) adds presets after `names`. The result has no "preset" key. ConfigError names
// an unknown preset.
nlohmann::json a3c_preset(const std::string& names, const nlohmann::json& overrides);
}  // namespace shoal::a3c
