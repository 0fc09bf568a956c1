"""Returned arrays do not change under the caller by default (copy=True, as gymnasium's
SyncVectorEnv); copy=False is the explicit zero-copy opt-in."""

import numpy as np
import pytest

import shoal
from conftest import REAL_GYMNASIUM

import gymnasium

MODES = ["NextStep", "SameStep", "Disabled"]


def arrays(tree, path=""):
    """Every numpy array in a step/reset result (nested info dicts included), by path."""
    if isinstance(tree, np.ndarray):
        yield path, tree
    elif isinstance(tree, dict):
        for k, v in tree.items():
            yield from arrays(v, f"{path}/{k}")
    elif isinstance(tree, (tuple, list)):
        for i, v in enumerate(tree):
            yield from arrays(v, f"{path}[{i}]")


def keep_everything(envs, mode, steps):
    """Runs the env, keeping every returned array next to a copy made when it was returned."""
    kept = []
    out = envs.reset(seed=0)
    kept += [(p, a, a.copy()) for p, a in arrays(out, "reset")]
    rng = np.random.default_rng(0)
    done = np.zeros(envs.num_envs, dtype=bool)
    for t in range(steps):
        if mode == "Disabled" and done.any():
            out = envs.reset(options={"reset_mask": done.copy()})
            kept += [(p, a, a.copy()) for p, a in arrays(out, f"reset{t}")]
        out = envs.step(rng.integers(0, envs.single_action_space.n, envs.num_envs))
        done = np.logical_or(out[2], out[3])
        kept += [(p, a, a.copy()) for p, a in arrays(out, f"step{t}")]
    return kept


def unchanged(kept):
    return [p for p, a, was in kept if a.dtype != object and not np.array_equal(a, was)]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_id", ["CartPole-v1", "FishMaze-v0", "MonsterKong-v0"])
def test_default_arrays_never_change_afterwards(env_id, mode):
    envs = shoal.make_vec(env_id, 16, autoreset_mode=mode, max_episode_steps=6,
                          record_episode_statistics=True)
    kept = keep_everything(envs, mode, 30)
    assert unchanged(kept) == []
    # Fresh arrays: the caller may write to them.
    envs.reset(seed=1)
    obs, rew, *_ = envs.step(np.zeros(16, dtype=np.int32))
    assert obs.flags.writeable and rew.flags.writeable and obs.flags.owndata


@pytest.mark.skipif(not REAL_GYMNASIUM, reason="the reference needs gymnasium itself")
@pytest.mark.parametrize("mode", MODES)
def test_sync_vector_env_gives_the_same_guarantee(mode):
    """The reference: SyncVectorEnv's default (copy=True) passes the same check."""
    envs = gymnasium.vector.SyncVectorEnv(
        [lambda: gymnasium.make("CartPole-v1", max_episode_steps=6) for _ in range(16)],
        autoreset_mode=gymnasium.vector.AutoresetMode(mode))
    assert unchanged(keep_everything(envs, mode, 30)) == []


def test_zero_copy_is_opt_in_and_overwritten_in_place():
    envs = shoal.make_vec("FishMaze-v0", 32, copy=False)
    obs, _ = envs.reset(seed=0)
    obs2, rew, *_ = envs.step(np.zeros(32, dtype=np.int32))
    assert obs2 is obs  # the same engine buffer, updated in place
    assert not obs.flags.writeable and not rew.flags.writeable
    with pytest.raises(ValueError):
        obs[0] = 1
    # The rule it documents: the next call overwrites what an earlier call returned.
    cart = shoal.make_vec("CartPole-v1", 8, copy=False)
    first, _ = cart.reset(seed=0)
    was = first.copy()
    cart.step(np.ones(8, dtype=np.int32))
    assert not np.array_equal(first, was)


@pytest.mark.parametrize("mode", MODES)
def test_copy_and_zero_copy_give_the_same_values(mode):
    a = shoal.make_vec("CartPole-v1", 64, autoreset_mode=mode, max_episode_steps=9)
    b = shoal.make_vec("CartPole-v1", 64, autoreset_mode=mode, max_episode_steps=9, copy=False)
    ka = keep_everything(a, mode, 25)
    kb = keep_everything(b, mode, 25)
    assert [p for p, _, _ in ka] == [p for p, _, _ in kb]
    for (p, _, x), (_, _, y) in zip(ka, kb):
        assert np.array_equal(x, y), p
