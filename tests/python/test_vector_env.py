"""The Gymnasium VectorEnv contract of shoal.make_vec, step by step (docs/engine.md: "The engine
contract")."""

import numpy as np
import pytest

import shoal

START, MID, GOAL = 7, 8, 9
E, W, N = 1, 3, 0


def make(corridor, mode, n=1, **kw):
    return shoal.make_vec("FishMaze-v0", n, seed=0, autoreset_mode=mode, map=corridor, **kw)


def test_spaces_and_metadata():
    envs = shoal.make_vec("FishMaze-v0", 16)
    assert envs.num_envs == 16
    assert envs.single_observation_space.n == 100
    assert envs.single_action_space.n == 4
    assert envs.action_space.shape == (16,)
    assert envs.observation_space.shape == (16,)
    assert str(getattr(envs.metadata["autoreset_mode"], "value", envs.metadata["autoreset_mode"])) == "NextStep"
    cart = shoal.make_vec("CartPole-v1", 4)
    assert cart.single_observation_space.shape == (4,)
    assert cart.single_observation_space.dtype == np.float32
    assert cart.single_observation_space.high[0] == pytest.approx(4.8)
    assert np.isinf(cart.single_observation_space.high[1])
    assert cart.observation_space.shape == (4, 4)


def test_next_step(corridor):
    envs = make(corridor, "NextStep")
    obs, info = envs.reset(seed=0)
    assert obs.tolist() == [START] and info["errors"].tolist() == [0]
    obs, rew, term, trunc, info = envs.step(np.array([E]))
    assert obs.tolist() == [MID] and rew.tolist() == [-1.0]
    obs, rew, term, trunc, info = envs.step(np.array([E]))
    assert obs.tolist() == [GOAL] and rew.tolist() == [100.0]
    assert term.tolist() == [True] and trunc.tolist() == [False]
    assert info["_errors"].tolist() == [True] and info["errors"].tolist() == [0]
    assert "episode" not in info
    obs, rew, term, trunc, info = envs.step(np.array([W]))  # reset step: action ignored
    assert obs.tolist() == [START] and rew.tolist() == [0.0]
    assert term.tolist() == [False] and trunc.tolist() == [False]


def test_same_step(corridor):
    envs = make(corridor, "SameStep")
    envs.reset(seed=0)
    _, _, _, _, info = envs.step(np.array([E]))
    assert info["_final_obs"].tolist() == [False]
    obs, rew, term, trunc, info = envs.step(np.array([E]))
    assert obs.tolist() == [START]  # already reset
    assert term.tolist() == [True] and rew.tolist() == [100.0]
    assert info["_final_obs"].tolist() == [True] and info["final_obs"].tolist() == [GOAL]
    obs, rew, *_ = envs.step(np.array([E]))
    assert obs.tolist() == [MID] and rew.tolist() == [-1.0]


def test_disabled_requires_masked_reset(corridor):
    envs = make(corridor, "Disabled", n=2)
    envs.reset(seed=0)
    envs.step(np.array([E, N]))
    _, _, term, _, _ = envs.step(np.array([E, N]))
    assert term.tolist() == [True, False]
    with pytest.raises(ValueError, match="env 0 has finished its episode"):
        envs.step(np.array([N, N]))
    obs, _ = envs.reset(options={"reset_mask": np.array([True, False])})
    assert obs.tolist() == [START, START]
    obs, *_ = envs.step(np.array([E, E]))
    assert obs.tolist() == [MID, MID]


def test_truncation_and_termination_together(corridor):
    envs = make(corridor, "NextStep", max_episode_steps=2)
    envs.reset(seed=0)
    envs.step(np.array([E]))
    _, _, term, trunc, _ = envs.step(np.array([E]))
    assert term.tolist() == [True] and trunc.tolist() == [True]


def test_partial_reset_keeps_the_others(corridor):
    envs = make(corridor, "NextStep", n=3)
    envs.reset(seed=0)
    envs.step(np.array([E, E, E]))
    obs, *_ = envs.reset(options={"reset_mask": np.array([True, False, False])})
    assert obs.tolist() == [START, MID, MID]


def test_episode_statistics_only_when_asked(corridor):
    envs = make(corridor, "NextStep", record_episode_statistics=True)
    envs.reset(seed=0)
    envs.step(np.array([E]))
    _, _, _, _, info = envs.step(np.array([E]))
    assert info["_episode"].tolist() == [True]
    assert info["episode"]["r"].tolist() == [99.0] and info["episode"]["l"].tolist() == [2]
    assert info["episode"]["t"][0] >= 0


def test_mnist_goal_and_state_infos():
    try:
        envs = shoal.make_vec("MnistGame-v0", 16, seed=0)
    except OSError as e:
        from conftest import skip_without_mnist
        skip_without_mnist(e)
    obs, info = envs.reset(seed=0)
    assert obs.shape == (16, 28, 28) and obs.dtype == np.uint8
    assert info["goal"].shape == (16, 28, 28)
    assert info["goal_digit"].tolist() == [0] * 16 and info["_digit"].all()
    assert np.all(info["digit"] != 0)
    assert envs.single_observation_space.shape == (28, 28)


def test_seeding_is_reproducible():
    def run(seed):
        envs = shoal.make_vec("FishMaze-v0", 64, copy=True)
        trace = [envs.reset(seed=seed)[0]]
        rng = np.random.default_rng(1)
        for _ in range(50):
            trace.append(envs.step(rng.integers(0, 4, 64))[0])
        return np.stack(trace)
    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))
    # A seed list equals seed + i.
    a = shoal.make_vec("FishMaze-v0", 8).reset(seed=100)[0].copy()
    b = shoal.make_vec("FishMaze-v0", 8).reset(seed=list(range(100, 108)))[0]
    assert np.array_equal(a, b)


def test_bad_inputs():
    envs = shoal.make_vec("FishMaze-v0", 4)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4,\), got \(3,\)"):
        envs.step(np.zeros(3, dtype=np.int32))
    with pytest.raises(TypeError, match="int32 or int64"):
        envs.step(np.zeros(4, dtype=np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        envs.step(np.zeros(8, dtype=np.int32)[::2])
    with pytest.raises(ValueError, match=r"action 4 of env 2 is out of range \[0, 3\]"):
        envs.step(np.array([0, 1, 4, 0]))
    with pytest.raises(ValueError, match="action -1 of env 0"):
        envs.step(np.array([-1, 0, 0, 0], dtype=np.int32))
    with pytest.raises(ValueError, match=f"action {2**40} of env 1"):
        envs.step(np.array([0, 2**40, 0, 0]))
    want = r"reset_mask must be a 1-D numpy bool array of shape \(4,\)"
    with pytest.raises(ValueError, match=want + r", got shape \(3,\) dtype bool"):
        envs.reset(options={"reset_mask": np.ones(3, dtype=bool)})
    with pytest.raises(ValueError, match=want + r", got shape \(4,\) dtype float64"):
        envs.reset(options={"reset_mask": np.ones(4)})
    with pytest.raises(ValueError, match=want + r", got shape \(4,\) dtype uint8"):
        envs.reset(options={"reset_mask": np.ones(4, dtype=np.uint8)})
    with pytest.raises(ValueError, match=want + r", got shape \(1, 4\) dtype bool"):
        envs.reset(options={"reset_mask": np.ones((1, 4), dtype=bool)})
    with pytest.raises(ValueError, match=want + ", got list"):
        envs.reset(options={"reset_mask": [True] * 4})
    seed_rule = r"a seed is an integer in \[0, 2\*\*64\)"
    with pytest.raises(ValueError, match=r"seed = -1: " + seed_rule):
        envs.reset(seed=-1)
    with pytest.raises(ValueError, match=f"seed = {2**70}: " + seed_rule):
        envs.reset(seed=2**70)
    with pytest.raises(ValueError, match=r"seed = 1.5: " + seed_rule):
        envs.reset(seed=1.5)
    with pytest.raises(ValueError, match=r"seed\[2\] = -3: " + seed_rule):
        envs.reset(seed=[0, 1, -3, None])
    with pytest.raises(ValueError, match="seed list has length 3, expected num_envs = 4"):
        envs.reset(seed=[0, 1, 2])
    with pytest.raises(ValueError, match=r"seed = -1: " + seed_rule):
        shoal.make_vec("FishMaze-v0", 4, seed=-1)
    # The largest seed is fine.
    envs.reset(seed=2**64 - 4)
    with pytest.raises(MemoryError, match=r"FishMaze-v0: a batch of 1000000000000 envs needs "
                                          r"\d+ bytes .* could not be allocated") as e:
        shoal.make_vec("FishMaze-v0", 10**12)
    assert isinstance(e.value, shoal.AllocationError)
    # At least the runner's own 28 bytes per env (seed 8, episode 4, pending 1, reward 4, the two
    # flags 2, return 4, length 4, final mask 1).
    assert int(str(e.value).split("needs ")[1].split()[0]) >= 28 * 10**12
    with pytest.raises(ValueError, match="unknown env id 'Nope-v0'"):
        shoal.make_vec("Nope-v0", 4)
    with pytest.raises(ValueError, match="unknown config key 'max_steps'"):
        shoal.make_vec("FishMaze-v0", 4, max_steps=3)
    with pytest.raises(ValueError, match="autoreset_mode 'Sometimes'"):
        shoal.make_vec("FishMaze-v0", 4, autoreset_mode="Sometimes")
    with pytest.raises(OSError, match="map file not found"):
        shoal.make_vec("FishMaze-v0", 4, map="missing.txt")
    # Nothing was stepped by the rejected calls.
    assert envs.step(np.zeros(4, dtype=np.int32))[0].shape == (4,)


@pytest.mark.parametrize("env_id", sorted(shoal.registered_envs()))
def test_rollout_matches_cpp(env_id):
    from conftest import hashed_actions
    n, steps, seed = 257, 60, 9
    try:
        ref = shoal._shoal.reference_rollout(env_id, n, seed, steps)
    except OSError as e:  # the MNIST set is fetched by scripts/fetch_mnist.sh
        from conftest import skip_without_mnist
        skip_without_mnist(e)
    envs = shoal.make_vec(env_id, n, num_threads=2, chunk=50)
    envs.reset(seed=seed)
    for t in range(steps):
        obs, rew, term, trunc, _ = envs.step(hashed_actions(n, t + 1, envs.single_action_space.n))
        assert np.array_equal(obs, ref["obs"][t]), f"obs differ at step {t}"
        assert np.array_equal(rew, ref["reward"][t])
        assert np.array_equal(term, ref["terminated"][t])
        assert np.array_equal(trunc, ref["truncated"][t])
