"""The time limit a vector env reports (max_episode_steps, spec.max_episode_steps) is the agent
step on which its episodes are truncated, for every env and every Monster Kong preset: a client
that reads it to bootstrap time-outs (Gymnasium's TimeLimit semantics) must get the step the
engine truncates on. README.md, "Using it from Python"; docs/monster_kong.md, "Time limits"."""

import numpy as np
import pytest

import gymnasium
import shoal
from conftest import REAL_GYMNASIUM, hashed_actions, needs_gymnasium, skip_without_mnist

# Standing still on this map never ends an episode: only a time limit does (the fire pit of
# tests/envs/monster_kong/monster_kong_scenario_test.cpp, in the map file's codes: 9 wall, 21 start,
# 12 fire, 20 princess).
STANDING_MAP = """9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9
9,0,0,0,0,0,0,0,0,0,0,0,0,0,0,9
9,0,0,0,0,0,0,0,0,0,0,0,0,0,0,9
9,21,0,0,12,0,0,0,0,0,0,0,0,0,20,9
9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9
"""
KONG_STAY = 5


def make(env_id, n, **kw):
    try:
        return shoal.make_vec(env_id, n, **kw)
    except OSError as e:  # the MNIST set (scripts/fetch_mnist.sh, python3 -m shoal.data)
        skip_without_mnist(e)


@pytest.mark.parametrize("env_id", sorted(shoal.registered_envs()))
def test_every_env_truncates_exactly_at_its_reported_limit(env_id):
    # A short limit, so that random actions reach it before most natural ends. SameStep: every
    # step is a real step of some episode, so lengths are counted here without exceptions.
    limit, n = 9, 32
    extra = {"obs": "grid"} if env_id == "MonsterKong-v0" else {}
    envs = make(env_id, n, seed=3, autoreset_mode="SameStep", max_episode_steps=limit, **extra)
    assert envs.max_episode_steps == limit
    assert envs.spec.max_episode_steps == limit
    envs.reset(seed=3)
    length = np.zeros(n, dtype=np.int64)
    truncations = 0
    for t in range(1, 4 * limit):
        _, _, term, trunc, _ = envs.step(hashed_actions(n, t, envs.single_action_space.n))
        length += 1
        assert np.array_equal(trunc, length == limit), f"step {t}: lengths {length.tolist()}"
        truncations += int(trunc.sum())
        length[np.logical_or(term, trunc)] = 0
    assert truncations > 0


@pytest.mark.parametrize("env_id", sorted(shoal.registered_envs()))
def test_default_limit_is_the_configured_one_where_nothing_else_ends_episodes(env_id):
    envs = make(env_id, 2)
    if env_id == "MonsterKong-v0":
        # The reference preset's frame limit comes first (the next test).
        assert envs.max_episode_steps == 501
    else:
        assert envs.max_episode_steps == envs.config["max_episode_steps"]
    assert envs.spec.max_episode_steps == envs.max_episode_steps


# (config, the agent step the episode is truncated on). The reference preset ends an episode on
# the step that plays frame 2,001: 501 at repeat 4 (500 * 4 + 1), 667 at repeat 3; at repeat 1
# max_episode_steps (2,000) comes first. The ple preset has no frame limit.
KONG_CASES = [
    ({}, 501),
    ({"action_repeat": 1}, 2000),
    ({"action_repeat": 3}, 667),
    ({"action_repeat": 4, "max_episode_steps": 300}, 300),
    ({"max_episode_frames": 0, "max_episode_steps": 700}, 700),
    ({"preset": "ple"}, 2000),
    ({"preset": "ple", "max_episode_frames": 401, "action_repeat": 2}, 201),
]


@pytest.mark.parametrize("config,last_step", KONG_CASES, ids=[str(c) for c, _ in KONG_CASES])
def test_monster_kong_reports_the_step_its_presets_truncate_on(tmp_path, config, last_step):
    path = tmp_path / "standing.csv"
    path.write_text(STANDING_MAP)
    envs = shoal.make_vec("MonsterKong-v0", 2, seed=0, obs="grid", maps=[str(path)],
                          autoreset_mode="SameStep", record_episode_statistics=True, **config)
    assert envs.max_episode_steps == last_step
    assert envs.spec.max_episode_steps == last_step
    envs.reset(seed=0)
    stay = np.full(2, KONG_STAY)
    for t in range(1, last_step + 1):
        _, _, term, trunc, infos = envs.step(stay)
        assert not term.any(), f"step {t}"
        assert trunc.tolist() == [t == last_step] * 2, f"step {t}"
    assert infos["episode"]["l"].tolist() == [last_step] * 2


def test_spec_of_shoal_make_vec():
    envs = shoal.make_vec("FishMaze-v0", 4, seed=5, max_episode_steps=30)
    spec = envs.spec
    assert spec.id == "shoal/FishMaze-v0"
    assert spec.max_episode_steps == 30
    assert spec.vector_entry_point == "shoal.vector:make_vec"
    assert spec.kwargs == {"env_id": "FishMaze-v0", "num_envs": 4, "seed": 5,
                           "vectorization_mode": "vector_entry_point", "max_episode_steps": 30}
    if REAL_GYMNASIUM:
        assert isinstance(spec, gymnasium.envs.registration.EnvSpec)


def test_spec_through_gymnasium_make_vec_has_the_limit_that_applies():
    # Gymnasium's make_vec replaces the spec with its registry entry, which has no limit (it
    # depends on the config); the env keeps its own. The stand-in returns shoal's spec.
    envs = gymnasium.make_vec("shoal/MonsterKong-v0", num_envs=2,
                              vectorization_mode="vector_entry_point", obs="grid")
    assert envs.spec.id == "shoal/MonsterKong-v0"
    assert envs.spec.max_episode_steps == 501
    assert envs.spec.kwargs["env_id"] == "MonsterKong-v0"
    assert envs.spec.kwargs["obs"] == "grid"


@needs_gymnasium
def test_gymnasium_make_vec_of_a_spec_makes_the_same_batch():
    envs = shoal.make_vec("CartPole-v1", 3, seed=1, autoreset_mode="SameStep",
                          max_episode_steps=50)
    again = gymnasium.make_vec(envs.spec)
    assert again.num_envs == 3
    assert again.max_episode_steps == 50
    assert again._mode == "SameStep"
    a, _ = envs.reset(seed=1)
    b, _ = again.reset(seed=1)
    assert np.array_equal(a, b)
