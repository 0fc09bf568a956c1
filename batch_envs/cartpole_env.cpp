#include "batch_envs/cartpole_env.h"

#include <limits>

#include "batch_envs/config.h"
#include "batch_envs/vector_env.h"
#include "kernels/error.h"

namespace shoal {
namespace {

constexpr const char* kId = "CartPole-v1";

const nlohmann::json& defaults() {
  static const CartPoleModel m;
  static const nlohmann::json d = {{"gravity", m.gravity},     {"masscart", m.masscart},
                                   {"masspole", m.masspole},   {"length", m.length},
                                   {"force_mag", m.force_mag}, {"tau", m.tau},
                                   {"max_episode_steps", 500}};
  return d;
}

double positive(const nlohmann::json& config, const char* key) {
  const double v = config_double(kId, config, key);
  if (!(v > 0))
    throw ConfigError(std::string(kId) + ": config key '" + key + "' = " + std::to_string(v) +
                      " must be > 0");
  return v;
}

}  // namespace

EnvSpec cartpole_spec(const nlohmann::json& user_config) {
  EnvSpec spec;
  spec.id = kId;
  spec.config = merge_config(kId, defaults(), user_config);
  spec.max_episode_steps =
      static_cast<int32_t>(config_int(kId, spec.config, "max_episode_steps", 1, 1 << 30));
  spec.num_actions = kCartPoleNumActions;
  spec.action = {"action", DType::Int32, {}, 0, kCartPoleNumActions - 1};
  // Gymnasium's observation bounds: twice the termination thresholds, unbounded speeds.
  const CartPoleModel m;
  const double inf = std::numeric_limits<double>::infinity();
  spec.observation = {"state", DType::Float32, {4}, -inf, inf};
  spec.observation.low_elems = {-2 * m.x_threshold, -inf, -2 * m.theta_threshold, -inf};
  spec.observation.high_elems = {2 * m.x_threshold, inf, 2 * m.theta_threshold, inf};
  // Per step: action 4, state 32 read + 32 written, obs 16, reward 4, flags 2, episode
  // return and length 16, pending 1.
  spec.bytes_per_step = 4 + 64 + 16 + 4 + 2 + 16 + 1;
  return spec;
}

std::unique_ptr<BatchEnv> make_cartpole(const nlohmann::json& user_config, int64_t num_envs,
                                        AutoresetMode mode) {
  EnvSpec spec = cartpole_spec(user_config);
  CartPoleModel model;
  model.gravity = positive(spec.config, "gravity");
  model.masscart = positive(spec.config, "masscart");
  model.masspole = positive(spec.config, "masspole");
  model.length = positive(spec.config, "length");
  model.force_mag = positive(spec.config, "force_mag");
  model.tau = positive(spec.config, "tau");
  return std::make_unique<VectorEnv<CartPoleEnv>>(std::move(spec), num_envs, mode, model);
}

}  // namespace shoal
