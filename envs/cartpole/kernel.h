#pragma once
// CartPole step kernel: Gymnasium's CartPole-v1 equations (Barto, Sutton & Anderson 1983) with
// Euler integration, in double precision like Gymnasium, observations written as float32.

#include <cmath>
#include <cstdint>

#include "core/aligned_buffer.h"
#include "core/rng.h"
#include "core/sincos.h"
#include "core/step_result.h"

namespace shoal {

inline constexpr int kCartPoleNumActions = 2;  // push left, push right

struct CartPoleModel {
  double gravity = 9.8;
  double masscart = 1.0;
  double masspole = 0.1;
  double length = 0.5;  // half the pole's length
  double force_mag = 10.0;
  double tau = 0.02;  // seconds between state updates
  double theta_threshold = 12.0 * 2.0 * 3.14159265358979323846 / 360.0;
  double x_threshold = 2.4;
  double reset_bound = 0.05;  // reset draws every state variable from U(-b, b)

  double total_mass() const { return masscart + masspole; }
  double polemass_length() const { return masspole * length; }
};

// The state columns, each declared once (one double per env) and expanded below; their order is
// the observation's.
#define SHOAL_CARTPOLE_FIELDS(X) \
  X(x)                           \
  X(x_dot)                       \
  X(theta) /* pole angle, rad */ \
  X(theta_dot)

#define SHOAL_CARTPOLE_COUNT(name) +1
inline constexpr int kCartPoleStateSize = 0 SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_COUNT);
#undef SHOAL_CARTPOLE_COUNT

struct CartPoleState {
  explicit CartPoleState(int64_t n)
      :
#define SHOAL_CARTPOLE_SIZE(name) name(n),
        SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_SIZE)
#undef SHOAL_CARTPOLE_SIZE
            obs(n * kCartPoleStateSize) {
  }
#define SHOAL_CARTPOLE_COLUMN(name) AlignedBuffer<double> name;  // (N)
  SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_COLUMN)
#undef SHOAL_CARTPOLE_COLUMN
  AlignedBuffer<float> obs;  // (N x 4) the fields in list order, as float32
};

inline void cartpole_write_obs(CartPoleState& s, int64_t i) {
  int64_t k = kCartPoleStateSize * i;
#define SHOAL_CARTPOLE_OBS(name) s.obs[k++] = static_cast<float>(s.name[i]);
  SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_OBS)
#undef SHOAL_CARTPOLE_OBS
}

// Four uniform draws in [-b, b) from one Philox call.
inline void cartpole_reset(const CartPoleModel& m, CartPoleState& s, int64_t i, CounterRng& rng) {
  const auto u = rng.next4();
  auto uniform = [&](uint32_t bits) {
    return (static_cast<double>(bits) * 0x1.0p-32 * 2.0 - 1.0) * m.reset_bound;
  };
  s.x[i] = uniform(u[0]);
  s.x_dot[i] = uniform(u[1]);
  s.theta[i] = uniform(u[2]);
  s.theta_dot[i] = uniform(u[3]);
  cartpole_write_obs(s, i);
}

// The chunk view of a batch: raw column pointers and the constants as plain scalars (see
// FishMazeStepper), so that the compiler keeps all of them in registers and vectorises the loop.
class CartPoleStepper {
 public:
  CartPoleStepper(const CartPoleModel& m, CartPoleState& s)
      : force_mag_(m.force_mag),
        gravity_(m.gravity),
        length_(m.length),
        tau_(m.tau),
        pml_over_mass_(m.polemass_length() / m.total_mass()),
        masspole_over_mass_(m.masspole / m.total_mass()),
        inv_total_mass_(1.0 / m.total_mass()),
        x_threshold_(m.x_threshold),
        theta_threshold_(m.theta_threshold),
#define SHOAL_CARTPOLE_POINTER(name) name##_(s.name.data()),
        SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_POINTER)
#undef SHOAL_CARTPOLE_POINTER
            obs_(s.obs.data()) {
  }

  // One Euler step of env i; reward 1 on every step, the terminal one included (Gymnasium).
  // The expressions follow Gymnasium's, with the divisions by the total mass folded into
  // constants (a difference in the last bit at most).
  StepResult step(int64_t i, int32_t action) const {
    const double force = action == 1 ? force_mag_ : -force_mag_;
    const double x = x_[i], x_dot = x_dot_[i], theta = theta_[i], theta_dot = theta_dot_[i];
    const SinCos sc = sincos_poly(theta);
    const double temp = force * inv_total_mass_ + pml_over_mass_ * theta_dot * theta_dot * sc.sin;
    const double thetaacc = (gravity_ * sc.sin - sc.cos * temp) /
                            (length_ * (4.0 / 3.0 - masspole_over_mass_ * sc.cos * sc.cos));
    const double xacc = temp - pml_over_mass_ * thetaacc * sc.cos;
    const double nx = x + tau_ * x_dot, nx_dot = x_dot + tau_ * xacc;
    const double ntheta = theta + tau_ * theta_dot, ntheta_dot = theta_dot + tau_ * thetaacc;
    x_[i] = nx;
    x_dot_[i] = nx_dot;
    theta_[i] = ntheta;
    theta_dot_[i] = ntheta_dot;
    obs_[4 * i + 0] = static_cast<float>(nx);
    obs_[4 * i + 1] = static_cast<float>(nx_dot);
    obs_[4 * i + 2] = static_cast<float>(ntheta);
    obs_[4 * i + 3] = static_cast<float>(ntheta_dot);
    const bool terminated = (nx < -x_threshold_) | (nx > x_threshold_) |
                            (ntheta < -theta_threshold_) | (ntheta > theta_threshold_);
    return {1.0f, terminated};
  }

 private:
  double force_mag_, gravity_, length_, tau_;
  double pml_over_mass_, masspole_over_mass_, inv_total_mass_;
  double x_threshold_, theta_threshold_;
#define SHOAL_CARTPOLE_MEMBER(name) double* name##_;
  SHOAL_CARTPOLE_FIELDS(SHOAL_CARTPOLE_MEMBER)
#undef SHOAL_CARTPOLE_MEMBER
  float* obs_;
};

}  // namespace shoal
