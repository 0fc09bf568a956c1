"""CartPole-v1 through Python against Gymnasium's equations."""

import math

import numpy as np

import shoal


def gym_step(s, a):
    """Gymnasium's CartPoleEnv.step dynamics (euler), vectorised over rows of s."""
    gravity, masscart, masspole, length, force_mag, tau = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
    total_mass, pml = masscart + masspole, masspole * length
    x, x_dot, theta, theta_dot = s.astype(np.float64).T
    force = np.where(a == 1, force_mag, -force_mag)
    cos, sin = np.cos(theta), np.sin(theta)
    temp = (force + pml * theta_dot**2 * sin) / total_mass
    thetaacc = (gravity * sin - cos * temp) / (length * (4.0 / 3.0 - masspole * cos**2 / total_mass))
    xacc = temp - pml * thetaacc * cos / total_mass
    return np.stack([x + tau * x_dot, x_dot + tau * xacc, theta + tau * theta_dot,
                     theta_dot + tau * thetaacc], axis=1)


def test_dynamics_follow_gymnasium():
    envs = shoal.make_vec("CartPole-v1", 512, seed=0, copy=True)
    obs, _ = envs.reset(seed=0)
    assert np.all(np.abs(obs) <= 0.05)
    rng = np.random.default_rng(0)
    limit = 12 * 2 * math.pi / 360
    checked = 0
    for _ in range(100):
        a = rng.integers(0, 2, 512)
        nxt, rew, term, trunc, _ = envs.step(a)
        # Rows that were not reset this step continue from obs (float32 rounding allowed).
        fresh = np.abs(obs[:, 0]) <= 2.4
        want = gym_step(obs, a)
        ok = fresh & ~np.isnan(want).any(axis=1) & (np.abs(obs[:, 2]) <= limit)
        cont = ok & (rew == 1.0)
        np.testing.assert_allclose(nxt[cont], want[cont], rtol=1e-4, atol=1e-5)
        end = (np.abs(want[:, 0]) > 2.4) | (np.abs(want[:, 2]) > limit)
        assert np.array_equal(term[cont], end[cont])
        checked += cont.sum()
        obs = nxt
    assert checked > 20000
