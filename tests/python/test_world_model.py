"""The world-model planner from Python: train a tiny model on a toy glyph data set through the
binding, load its checkpoint, plan for a batch of MNIST-game observations and goal images."""

import json
import struct

import numpy as np
import pytest

import shoal


def write_glyph_idx(directory, per_digit=12):
    """A toy data set in MNIST's IDX format: digit d is a bright square at one of ten places."""
    rng = np.random.default_rng(0)
    n = 10 * per_digit
    images = rng.integers(0, 40, size=(n, 28, 28), dtype=np.uint8)
    labels = (np.arange(n) % 10).astype(np.uint8)
    for k, d in enumerate(labels):
        r, c = 2 + (d // 4) * 9, 2 + (d % 4) * 6
        images[k, r:r + 6, c:c + 6] = 255
    with open(directory / "train-images-idx3-ubyte", "wb") as f:
        f.write(struct.pack(">IIII", 0x803, n, 28, 28) + images.tobytes())
    with open(directory / "train-labels-idx1-ubyte", "wb") as f:
        f.write(struct.pack(">II", 0x801, n) + labels.tobytes())


def train_tiny(tmp_path_factory, channels):
    d = tmp_path_factory.mktemp("wm")
    write_glyph_idx(d)
    ckpt = str(d / "model.ckpt")
    config = {"data_dir": str(d), "latent": 16, "channels": channels, "goal_hidden": 16,
              "h_max": 2, "batch": 32, "initial_games": 40, "round_subsequences": 640,
              "samples": 1280, "lr": 3e-3, "threads": 2, "eval_every_rounds": 0,
              "checkpoint_every_rounds": 0, "progress": False, "log": "", "checkpoint": ckpt}
    stats = shoal.train_world_model(json.dumps(config))
    assert stats["samples"] == 1280
    return str(d), ckpt


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    return train_tiny(tmp_path_factory, 4)  # the encoder on im2col + GEMM


@pytest.fixture(scope="module")
def trained_direct(tmp_path_factory):
    return train_tiny(tmp_path_factory, 8)  # the encoder on the direct conv kernels


def game_batch(data_dir, n, seed=3):
    env = shoal.make_vec("MnistGame-v0", n, seed=seed, ops="complex", data_dir=data_dir)
    obs, info = env.reset(seed=seed)
    return env, np.array(obs), np.array(info["goal"])


def test_plan_shapes_and_ranges(trained):
    data_dir, ckpt = trained
    planner = shoal.WorldModelPlanner(ckpt, depth=5, num_threads=2)
    assert (planner.depth, planner.num_actions, planner.latent) == (5, 4, 16)
    assert planner.config["h_max"] == 2
    _, obs, goals = game_batch(data_dir, 24)
    actions, lengths, probs = planner.plan(obs, goals)
    assert actions.shape == (24, 5) and actions.dtype == np.int32
    assert lengths.shape == (24,) and probs.shape == (24,) and probs.dtype == np.float32
    assert ((lengths >= 1) & (lengths <= 5)).all()
    assert ((probs > 0) & (probs < 1)).all()
    for a, n in zip(actions, lengths):
        assert ((a[:n] >= 0) & (a[:n] < 4)).all() and (a[n:] == -1).all()
    z = planner.encode(obs)
    assert z.shape == (24, 16) and z.dtype == np.float32 and np.isfinite(z).all()


@pytest.mark.parametrize("model", ["trained", "trained_direct"])
def test_plans_do_not_depend_on_the_batch(model, request):
    data_dir, ckpt = request.getfixturevalue(model)
    one = shoal.WorldModelPlanner(ckpt, num_threads=1)
    two = shoal.WorldModelPlanner(ckpt, num_threads=2)
    _, obs, goals = game_batch(data_dir, 16)
    full = two.plan(obs, goals)
    # Four games, and three (fewer than a GEMM panel of the encoder's fc layer).
    for lo, hi in ((5, 9), (5, 8)):
        part = one.plan(obs[lo:hi].copy(), goals[lo:hi].copy())
        for f, p in zip(full, part):
            np.testing.assert_array_equal(f[lo:hi], p)
    z = two.encode(obs)
    np.testing.assert_array_equal(one.encode(obs[5:8].copy()), z[5:8])


def test_bad_inputs(trained):
    data_dir, ckpt = trained
    planner = shoal.WorldModelPlanner(ckpt)
    _, obs, goals = game_batch(data_dir, 4)
    with pytest.raises(ValueError, match=r"goals must have shape \(4, 28, 28\)"):
        planner.plan(obs, goals[:3])
    with pytest.raises(TypeError, match="uint8"):
        planner.plan(obs.astype(np.float32), goals)
    with pytest.raises(ValueError, match="shape"):
        planner.encode(obs.reshape(4, 784))
    with pytest.raises(OSError):
        shoal.WorldModelPlanner(data_dir + "/missing.ckpt")
    with pytest.raises(ValueError):
        shoal.WorldModelPlanner(ckpt, depth=0)
