"""Monster Kong's player camera from Python: camera="player" keeps the pixel shape and dtype,
puts the player in the middle of every frame, and is a ConfigError on a non-pixel observation
(docs/monster_kong.md, "Observations")."""

import numpy as np
import pytest

import shoal


def test_the_player_is_in_the_middle_of_every_frame():
    envs = shoal.make_vec("MonsterKong-v0", 8, obs="pixels", camera="player",
                          levels={"family": "target", "count": 0})
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (8, 4, 42, 42) and obs.dtype == np.uint8
    for _ in range(30):
        obs, _, _, _, _ = envs.step(envs.action_space.sample())
        # 42 samples over the 460-px window: the centre pixels sample the player box.
        assert (obs[:, :, 20:22, 20:22] == 255).all()
    envs.close()


def test_the_camera_needs_pixels():
    with pytest.raises(shoal.ConfigError, match="'camera' = \"player\" needs"):
        shoal.make_vec("MonsterKong-v0", 2, obs="symbolic", camera="player")
    with pytest.raises(shoal.ConfigError, match="'camera' = \"side\""):
        shoal.make_vec("MonsterKong-v0", 2, camera="side")
