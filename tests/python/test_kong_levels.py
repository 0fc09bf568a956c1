"""Generated Monster Kong levels from Python: shoal.make_vec and gymnasium.make_vec take a level
range as the `levels` keyword, the episode's level id is in info["level"], and bad ranges are
ConfigErrors (docs/monster_kong.md, "Generated levels")."""

import os
import subprocess
import sys

import numpy as np
import pytest

import shoal


def test_level_ids_come_from_the_range():
    envs = shoal.make_vec("MonsterKong-v0", 16, obs="symbolic",
                          levels={"family": "target", "start": 40, "count": 10})
    _, info = envs.reset(seed=3)
    seen = set(info["level"].tolist())
    for _ in range(100):
        _, _, _, _, info = envs.step(envs.action_space.sample())
        seen |= set(info["level"].tolist())
    assert seen <= set(range(40, 50)) and len(seen) >= 8
    envs.close()


def test_unlimited_ranges_and_seeds():
    a = shoal.make_vec("MonsterKong-v0", 4, obs="grid", levels={"family": "fire", "count": 0})
    b = shoal.make_vec("MonsterKong-v0", 4, obs="grid", levels={"family": "fire", "count": 0})
    obs_a, info_a = a.reset(seed=9)
    obs_b, info_b = b.reset(seed=9)
    assert np.array_equal(obs_a, obs_b) and np.array_equal(info_a["level"], info_b["level"])
    assert len(set(info_a["level"].tolist())) == 4


def test_bad_ranges_name_the_key():
    with pytest.raises(shoal.ConfigError, match="'levels.family' = \"maze\""):
        shoal.make_vec("MonsterKong-v0", 2, levels={"family": "maze"})
    with pytest.raises(shoal.ConfigError, match="'levels.count' = -1"):
        shoal.make_vec("MonsterKong-v0", 2, levels={"count": -1})


SCRIPT = r"""
import gymnasium
import shoal
envs = gymnasium.make_vec("shoal/MonsterKong-v0", num_envs=4, vectorization_mode="vector_entry_point",
                          obs="symbolic", levels={"family": "ladder", "start": 5, "count": 3})
_, info = envs.reset(seed=0)
assert set(info["level"].tolist()) <= {5, 6, 7}, info["level"]
print("ok")
"""


def test_gymnasium_make_vec_takes_levels():
    from conftest import GYMNASIUM_PATH
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([GYMNASIUM_PATH, env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "ok" in out.stdout
