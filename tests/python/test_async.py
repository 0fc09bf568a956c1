"""shoal.make_async, the EnvPool-style asynchronous vector env: a background thread steps the
groups with the GIL released. The tsan stage of scripts/test.sh runs this file and
test_lifetime.py under ThreadSanitizer (docs/sanitizers.md), so the threads here are checked
for data races as well as for their results."""

import numpy as np
import pytest

import shoal


def test_async_matches_sync():
    sync = shoal.make_vec("FishMaze-v0", 64, max_episode_steps=20, copy=True)
    sync_obs = [sync.reset(seed=5)[0]]
    actions = [np.random.default_rng(t).integers(0, 4, 64) for t in range(30)]
    for a in actions:
        sync_obs.append(sync.step(a)[0])
    envs = shoal.make_async("FishMaze-v0", 64, 16, seed=5, max_episode_steps=20)
    envs.async_reset()
    got = {}
    for _ in range(4):
        obs, _, _, _, info = envs.recv()
        got.setdefault(0, {})[info["env_id"][0]] = obs
    for t, a in enumerate(actions):
        for g in range(4):
            ids = np.arange(16 * g, 16 * g + 16)
            envs.send(a[ids], ids)
        for _ in range(4):
            obs, _, _, _, info = envs.recv()
            got.setdefault(t + 1, {})[info["env_id"][0]] = obs
    envs.close()
    for t in range(31):
        joined = np.concatenate([got[t][16 * g] for g in range(4)])
        assert np.array_equal(joined, sync_obs[t]), t
    with pytest.raises(ValueError, match="one group"):
        shoal.make_async("FishMaze-v0", 8, 4).send(np.zeros(4), np.array([1, 2, 3, 4]))


def _cartpole_actions(t, n):
    return np.random.default_rng(1000 + t).integers(0, 2, n)


def _fish_actions(t, n):
    return np.random.default_rng(t).integers(0, 4, n)


def test_the_caller_steps_its_own_envs_while_the_worker_steps():
    # The usual pattern: the caller works (here: steps a CartPole batch of its own, on two
    # threads) while the worker steps the group it was just sent, so two engines step at once
    # on two threads, each with its own OpenMP team and thread-count governor. Every result
    # must equal the same envs stepped alone, one call after another.
    n, group, steps = 2048, 512, 12
    fish = shoal.make_vec("FishMaze-v0", n, max_episode_steps=10, copy=True)
    fish_alone = [fish.reset(seed=3)[0]]
    for t in range(steps):
        fish_alone.append(fish.step(_fish_actions(t, n))[0])
    cart = shoal.make_vec("CartPole-v1", n, copy=True)
    cart_alone = [cart.reset(seed=4)[0]]
    for t in range(steps):
        cart_alone.append(cart.step(_cartpole_actions(t, n))[0])

    envs = shoal.make_async("FishMaze-v0", n, group, seed=3, max_episode_steps=10)
    caller = shoal.make_vec("CartPole-v1", n, copy=True)
    cart_got = [caller.reset(seed=4)[0]]
    fish_got = {}
    envs.async_reset()
    for t in range(steps + 1):
        for _ in range(n // group):
            obs, _, _, _, info = envs.recv()
            ids = info["env_id"]
            fish_got.setdefault(t, {})[int(ids[0])] = obs
            if t < steps:
                envs.send(_fish_actions(t, n)[ids], ids)
                # Runs while the worker steps the group just sent.
                if ids[0] == 0:
                    cart_got.append(caller.step(_cartpole_actions(t, n))[0])
    envs.close()
    for t in range(steps + 1):
        joined = np.concatenate([fish_got[t][g] for g in range(0, n, group)])
        assert np.array_equal(joined, fish_alone[t]), f"fish differs at step {t}"
        assert np.array_equal(cart_got[t], cart_alone[t]), f"CartPole differs at step {t}"
