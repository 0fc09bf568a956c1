#include "envs/cartpole/env.h"

#include <limits>

#include "batch_envs/config.h"
#include "batch_envs/vector_env.h"

namespace shoal {
namespace {

constexpr const char* kId = "CartPole-v1";

const nlohmann::json& defaults() {
  static const CartPoleModel m;
  static const nlohmann::json d = {{"gravity", m.gravity},     {"masscart", m.masscart},
                                   {"masspole", m.masspole},   {"length", m.length},
                                   {"force_mag", m.force_mag}, {"tau", m.tau}};
  return d;
}

}  // namespace

EnvSpec cartpole_spec(const nlohmann::json& user_config) {
  EnvSpec spec = common_env_spec(kId, defaults(), 500, user_config);
  set_discrete_actions(spec, {"push_left", "push_right"});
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
  model.gravity = config_positive(kId, spec.config, "gravity");
  model.masscart = config_positive(kId, spec.config, "masscart");
  model.masspole = config_positive(kId, spec.config, "masspole");
  model.length = config_positive(kId, spec.config, "length");
  model.force_mag = config_positive(kId, spec.config, "force_mag");
  model.tau = config_positive(kId, spec.config, "tau");
  return std::make_unique<VectorEnv<CartPoleEnv>>(std::move(spec), num_envs, mode, model);
}

}  // namespace shoal
