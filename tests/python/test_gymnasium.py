"""Integration with gymnasium: Gymnasium 1.3 itself where conftest.py finds it, else the
stand-in package in stand_in/. Run in a subprocess so that shoal imports it from the start."""

import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import numpy as np
import gymnasium
from gymnasium.wrappers.vector import RecordEpisodeStatistics
import shoal

# The class is a real gymnasium VectorEnv with gymnasium's spaces and AutoresetMode.
envs = gymnasium.make_vec("shoal/FishMaze-v0", num_envs=8, vectorization_mode="vector_entry_point",
                          max_episode_steps=30)
assert isinstance(envs, gymnasium.vector.VectorEnv)
assert isinstance(envs.single_action_space, gymnasium.spaces.Discrete)
assert isinstance(envs.observation_space, gymnasium.spaces.MultiDiscrete)
assert envs.metadata["autoreset_mode"] is gymnasium.vector.AutoresetMode.NEXT_STEP
assert "shoal/CartPole-v1" in gymnasium.registry

# Gymnasium's own statistics wrapper works on top: shoal writes no "episode" key by default.
wrapped = RecordEpisodeStatistics(envs)
wrapped.reset(seed=0)
seen = 0
for t in range(70):
    _, _, _, _, info = wrapped.step(np.full(8, t % 4))
    if "_episode" in info:
        seen += int(info["_episode"].sum())
        assert np.all(info["episode"]["l"][info["_episode"]] == 30)
assert seen == 16, seen

# ... and refuses an env that records its own statistics.
native = shoal.make_vec("FishMaze-v0", 8, max_episode_steps=2, record_episode_statistics=True)
wrapped = RecordEpisodeStatistics(native)
wrapped.reset(seed=0)
wrapped.step(np.zeros(8, dtype=np.int64))
try:
    wrapped.step(np.zeros(8, dtype=np.int64))
except ValueError as e:
    assert "already exist" in str(e)
else:
    raise AssertionError("expected the wrapper to refuse")
print("ok")
"""


def test_gymnasium_integration():
    from conftest import GYMNASIUM_PATH
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([GYMNASIUM_PATH, env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
