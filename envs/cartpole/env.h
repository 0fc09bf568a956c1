#pragma once
// "CartPole-v1": Gymnasium's classic-control cart-pole as a batch env, so shoal can be compared
// side by side with what Gymnasium users run today.
//
// Observation: float32 [x, x_dot, theta, theta_dot]. Actions: 0 push left, 1 push right.
// Reward 1 per step; terminated when |x| > 2.4 or |theta| > 12 degrees; 500-step limit.

#include <memory>
#include <nlohmann/json.hpp>

#include "batch_envs/batch_env.h"
#include "envs/cartpole/kernel.h"

namespace shoal {

struct CartPoleEnv {
  using Model = CartPoleModel;
  using State = CartPoleState;

  static void reset(const Model& m, State& s, int64_t i, CounterRng& rng) {
    cartpole_reset(m, s, i, rng);
  }
  static void clear_stats(State&, int64_t) {}
  struct Stepper {
    Stepper(const Model& m, State& s) : kernel(m, s) {}
    StepResult step(int64_t i, int32_t a, CounterRng&) const { return kernel.step(i, a); }
    CartPoleStepper kernel;
  };
  static const std::byte* observation(const State& s) {
    return reinterpret_cast<const std::byte*>(s.obs.data());
  }
  static const int32_t* info(const State&, std::size_t) { return nullptr; }
  template <class F>
  static void columns(State& s, F&& f) {
#define SHOAL_CARTPOLE_VISIT(name) f(#name, s.name);
    SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_VISIT)
#undef SHOAL_CARTPOLE_VISIT
    f("obs", s.obs);
  }
};

// Default config: Gymnasium's constants ("gravity", "masscart", "masspole", "length",
// "force_mag", "tau") and "max_episode_steps": 500.
EnvSpec cartpole_spec(const nlohmann::json& user_config);

std::unique_ptr<BatchEnv> make_cartpole(const nlohmann::json& user_config, int64_t num_envs,
                                        AutoresetMode mode);

}  // namespace shoal
