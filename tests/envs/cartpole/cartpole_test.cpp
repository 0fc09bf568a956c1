// CartPole-v1 against Gymnasium's equations, and its episode rules.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "batch_envs/registry.h"
#include "batch_envs/vector_env.h"
#include "core/error.h"
#include "envs/cartpole/env.h"

namespace shoal {
namespace {

// Gymnasium's CartPoleEnv.step, transcribed line by line (euler integrator).
struct GymState {
  double x, x_dot, theta, theta_dot;
};
GymState gym_step(GymState s, int action) {
  const double gravity = 9.8, masscart = 1.0, masspole = 0.1, total_mass = masspole + masscart;
  const double length = 0.5, polemass_length = masspole * length, force_mag = 10.0, tau = 0.02;
  const double force = action == 1 ? force_mag : -force_mag;
  const double costheta = std::cos(s.theta), sintheta = std::sin(s.theta);
  const double temp = (force + polemass_length * std::pow(s.theta_dot, 2) * sintheta) / total_mass;
  const double thetaacc = (gravity * sintheta - costheta * temp) /
                          (length * (4.0 / 3.0 - masspole * std::pow(costheta, 2) / total_mass));
  const double xacc = temp - polemass_length * thetaacc * costheta / total_mass;
  return {s.x + tau * s.x_dot, s.x_dot + tau * xacc, s.theta + tau * s.theta_dot,
          s.theta_dot + tau * thetaacc};
}

TEST(CartPole, DynamicsMatchGymnasiumEquationsOnRandomStates) {
  constexpr int64_t kN = 4096;
  const CartPoleModel model;
  CartPoleState state(kN);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> pos(-2.4, 2.4), ang(-0.21, 0.21), vel(-3.0, 3.0);
  std::vector<GymState> want(kN);
  std::vector<int> action(kN);
  for (int64_t i = 0; i < kN; ++i) {
    const GymState s{pos(gen), vel(gen), ang(gen), vel(gen)};
    state.x[i] = s.x;
    state.x_dot[i] = s.x_dot;
    state.theta[i] = s.theta;
    state.theta_dot[i] = s.theta_dot;
    action[i] = static_cast<int>(gen() % 2);
    want[i] = gym_step(s, action[i]);
  }
  const CartPoleStepper stepper(model, state);
  int terminated = 0;
  for (int64_t i = 0; i < kN; ++i) {
    const auto r = stepper.step(i, action[i]);
    const GymState& w = want[i];
    EXPECT_NEAR(state.x[i], w.x, 1e-12);
    EXPECT_NEAR(state.x_dot[i], w.x_dot, 1e-12);
    EXPECT_NEAR(state.theta[i], w.theta, 1e-12);
    EXPECT_NEAR(state.theta_dot[i], w.theta_dot, 1e-12);
    EXPECT_EQ(state.obs[4 * i + 2], static_cast<float>(state.theta[i]));
    EXPECT_EQ(r.reward, 1.0f);
    const double limit = 12.0 * 2.0 * M_PI / 360.0;
    EXPECT_EQ(r.terminated, std::abs(w.x) > 2.4 || std::abs(w.theta) > limit) << i;
    terminated += r.terminated;
  }
  EXPECT_GT(terminated, 100);  // the sample crosses both thresholds
}

TEST(CartPole, ResetDrawsSmallStatesAndEpisodesEnd) {
  MakeOptions options;
  options.num_envs = 2000;
  options.parallel = {2, 0, false};
  auto env = make_env("CartPole-v1", options);
  env->reset(uint64_t{11});
  const auto obs = env->observation<float>();
  ASSERT_EQ(obs.size(), 8000u);
  float lo = 1, hi = -1;
  for (float v : obs) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GE(lo, -0.05f);
  EXPECT_LE(hi, 0.05f);
  EXPECT_LT(lo, -0.045f);  // and spread over the interval
  EXPECT_GT(hi, 0.045f);

  // Always pushing right topples every pole well before the 500-step limit.
  std::vector<int32_t> right(2000, 1);
  int ended = 0;
  for (int t = 0; t < 200; ++t) {
    env->step(right);
    for (int i = 0; i < 2000; ++i) {
      if (env->terminated()[i]) {
        ++ended;
        EXPECT_EQ(env->episode_return()[i], static_cast<float>(env->episode_length()[i]));
        EXPECT_FALSE(env->truncated()[i]);
      }
    }
  }
  EXPECT_GE(ended, 2000);
}

TEST(CartPole, TruncatesAt500Steps) {
  MakeOptions options;
  options.num_envs = 1;
  options.config = {{"gravity", 1e-9}, {"force_mag", 1e-9}};  // nothing moves
  auto env = make_env("CartPole-v1", options);
  env->reset(uint64_t{0});
  for (int t = 1; t <= 500; ++t) {
    env->step(std::vector<int32_t>{t % 2});
    ASSERT_EQ(env->truncated()[0], t == 500) << t;
    ASSERT_FALSE(env->terminated()[0]);
  }
  EXPECT_EQ(env->episode_return()[0], 500.0f);
  EXPECT_EQ(env->spec().max_episode_steps, 500);
}

// The physics constants follow the one rule of config_positive: finite and > 0 (infinity can
// come from C++ or Python, not from JSON text).
TEST(CartPole, PhysicsConstantsMustBeFinitePositiveNumbers) {
  auto error = [](const nlohmann::json& config) {
    try {
      make_cartpole(config, 1, AutoresetMode::NextStep);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using ::testing::AllOf;
  using ::testing::HasSubstr;
  const double inf = std::numeric_limits<double>::infinity();
  for (const char* key : {"gravity", "masscart", "masspole", "length", "force_mag", "tau"}) {
    SCOPED_TRACE(key);
    EXPECT_THAT(error({{key, 0.0}}), AllOf(HasSubstr(std::string("'") + key + "'"),
                                           HasSubstr("must be a positive number")));
    EXPECT_THAT(error({{key, -2.5}}), HasSubstr("-2.5"));
    EXPECT_THAT(error({{key, inf}}), HasSubstr("must be a positive number"));
  }
}

TEST(CartPole, TwoThreadsGiveTheSameRun) {
  auto run = [](int threads) {
    MakeOptions options;
    options.num_envs = 3000;
    options.parallel = {threads, 0, false};
    auto env = make_env("CartPole-v1", options);
    env->reset(uint64_t{5});
    std::vector<int32_t> actions(3000);
    std::vector<float> trace;
    for (int t = 0; t < 300; ++t) {
      for (int i = 0; i < 3000; ++i) actions[i] = (i * 7 + t * 3) % 5 < 2;
      env->step(actions);
      const auto obs = env->observation<float>();
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.insert(trace.end(), env->reward().begin(), env->reward().end());
    }
    return trace;
  };
  EXPECT_EQ(run(1), run(2));
}

}  // namespace
}  // namespace shoal
