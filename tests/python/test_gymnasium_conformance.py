"""shoal's vector envs against gymnasium's SyncVectorEnv, the reference behaviour.

CartPole-v1 exists in gymnasium, so shoal's is compared with SyncVectorEnv over gymnasium's own
CartPole directly, step by step, in each autoreset mode. The other envs have no gymnasium twin:
for them (and for CartPole on both sides) the rules of seeding, masked resets and final_info
are checked as relations that SyncVectorEnv also satisfies. The direct comparison needs
gymnasium itself (conftest.py finds it); the relations also run against the stand-in.
"""

import numpy as np
import pytest

import shoal
from conftest import REAL_GYMNASIUM, needs_gymnasium

import gymnasium

MODES = ["NextStep", "SameStep", "Disabled"]
N = 8


def _mnist_available():
    try:
        shoal.make_vec("MnistGame-v0", 1)
    except OSError:
        return False
    return True


SHOAL_ENVS = ["CartPole-v1", "FishMaze-v0", "MonsterKong-v0"] + (
    ["MnistGame-v0"] if _mnist_available() else [])
IMPLS = [("shoal", e) for e in SHOAL_ENVS] + ([("gymnasium", "CartPole-v1")] if REAL_GYMNASIUM
                                               else [])


def make(impl, mode, n=N, **kw):
    kind, env_id = impl
    if kind == "gymnasium":
        limit = kw.get("max_episode_steps", 500)
        return gymnasium.vector.SyncVectorEnv(
            [lambda: gymnasium.make(env_id, max_episode_steps=limit) for _ in range(n)],
            autoreset_mode=gymnasium.vector.AutoresetMode(mode))
    return shoal.make_vec(env_id, n, autoreset_mode=mode, **kw)


def policy(n, t, num_actions):
    return ((np.arange(n) * 7 + t * 3 + (np.arange(n) * t) // 5) % num_actions).astype(np.int64)


class Driver:
    """Steps an env with the deterministic policy; in Disabled mode it first resets (mask only,
    own streams) the envs that ended, as a training loop must."""

    def __init__(self, envs, mode):
        self.envs, self.mode, self.t = envs, mode, 0
        self.done = np.zeros(envs.num_envs, dtype=bool)

    def step(self):
        if self.mode == "Disabled" and self.done.any():
            self.envs.reset(options={"reset_mask": self.done.copy()})
        self.t += 1
        out = self.envs.step(policy(self.envs.num_envs, self.t, self.envs.single_action_space.n))
        self.done = np.logical_or(out[2], out[3])
        return out


def rows_equal(a, b, rows):
    return np.array_equal(np.asarray(a)[rows], np.asarray(b)[rows])


# -- seeding and masked resets: relations that SyncVectorEnv satisfies too --------------------
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("impl", IMPLS, ids=lambda i: ":".join(i))
def test_masked_reset_with_int_seed(impl, mode):
    a, b = make(impl, mode), make(impl, mode)
    da, db = Driver(a, mode), Driver(b, mode)
    a.reset(seed=1)
    b.reset(seed=1)
    for _ in range(5):
        da.step()
        obs_b = db.step()[0]
    mask = np.arange(N) % 3 == 0
    obs_a, _ = a.reset(seed=50, options={"reset_mask": mask.copy()})
    # Masked env i starts from seed 50 + i, exactly as in a batch freshly reset with 50 ...
    c = make(impl, mode)
    obs_c, _ = c.reset(seed=50)
    assert rows_equal(obs_a, obs_c, mask)
    # ... and the others keep their state.
    assert rows_equal(obs_a, obs_b, ~mask)
    da.done[mask] = False
    dc = Driver(c, mode)
    dc.t = da.t
    for _ in range(10):
        out_a, out_b, out_c = da.step(), db.step(), dc.step()
        for x, y, z in zip(out_a[:4], out_b[:4], out_c[:4]):
            assert rows_equal(x, y, ~mask)  # unmasked envs continue their episodes
            assert rows_equal(x, z, mask)   # masked envs run their new seeds' episodes


@pytest.mark.parametrize("with_mask", [True, False])
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("impl", IMPLS, ids=lambda i: ":".join(i))
def test_seed_list_none_keeps_the_envs_stream(impl, mode, with_mask):
    a, b = make(impl, mode), make(impl, mode)
    a.reset(seed=1)
    b.reset(seed=1)
    da, db = Driver(a, mode), Driver(b, mode)
    for _ in range(4):
        da.step()
        db.step()
    keep = np.arange(N) % 2 == 1
    seeds = [None if keep[i] else 60 + i for i in range(N)]
    options = {"reset_mask": np.ones(N, dtype=bool)} if with_mask else None
    obs_a, _ = a.reset(seed=seeds, options=options)
    # None: the env's next episode in its own stream, as a masked reset without a seed gives.
    obs_b, _ = b.reset(options={"reset_mask": keep.copy()})
    assert rows_equal(obs_a, obs_b, keep)
    fresh = make(impl, mode)
    obs_f, _ = fresh.reset(seed=60)
    assert rows_equal(obs_a, obs_f, ~keep)


# -- the direct comparison with SyncVectorEnv over gymnasium's CartPole -------------------------
class FedStart(gymnasium.Wrapper if REAL_GYMNASIUM else object):
    """gymnasium's CartPole, starting each episode from the next of the given states (shoal's,
    whose generator differs from numpy's), so that both sides play the same episodes; the
    dynamics, termination, time limit and rewards stay gymnasium's own."""

    def __init__(self, env, starts):
        super().__init__(env)
        self._starts = starts

    def reset(self, *, seed=None, options=None):
        _, info = self.env.reset(seed=seed, options=options)
        state = np.asarray(self._starts.pop(0), dtype=np.float64)
        self.env.unwrapped.state = state
        return state.astype(np.float32), info


def run(envs, mode, steps, record_starts=None):
    """The whole trace of a run: per call (obs, reward, terminated, truncated, infos)."""
    trace = [(envs.reset(seed=5)[0], None, None, None, {})]
    if record_starts is not None:
        for i in range(envs.num_envs):
            record_starts[i].append(trace[0][0][i].copy())
    done = np.zeros(envs.num_envs, dtype=bool)
    for t in range(1, steps + 1):
        if mode == "Disabled" and done.any():
            obs, infos = envs.reset(options={"reset_mask": done.copy()})
            trace.append((obs, None, None, None, infos))
            if record_starts is not None:
                for i in np.flatnonzero(done):
                    record_starts[i].append(obs[i].copy())
        obs, rew, term, trunc, infos = envs.step(policy(envs.num_envs, t, 2))
        trace.append((obs, rew, term, trunc, infos))
        # Where a new episode began, its start is in obs (SameStep: ended this step; NextStep:
        # ended on the previous step).
        started = np.logical_or(term, trunc) if mode == "SameStep" else (
            done if mode == "NextStep" else np.zeros_like(done))
        if record_starts is not None:
            for i in np.flatnonzero(started):
                record_starts[i].append(obs[i].copy())
        done = np.logical_or(term, trunc)
    return trace


def mask_of(infos, key, n):
    return np.asarray(infos.get("_" + key, np.zeros(n, dtype=bool)))


def compare_infos(ours, theirs, n, where, extra_ok=()):
    """Every key gymnasium writes, shoal writes with the same mask and, under it, the same
    values; every other mask shoal writes is empty (a key valid for no env)."""
    for key in theirs:
        if key.startswith("_") or (where.endswith("episode") and key == "t"):
            continue  # "t" is wall-clock time
        m = mask_of(theirs, key, n)
        assert np.array_equal(mask_of(ours, key, n), m), (where, key)
        if isinstance(theirs[key], dict):
            compare_infos(ours[key], theirs[key], n, f"{where}/{key}")
        elif key == "final_obs":
            for i in np.flatnonzero(m):
                np.testing.assert_allclose(ours[key][i], theirs[key][i], rtol=1e-4, atol=1e-5)
        else:
            np.testing.assert_allclose(np.asarray(ours[key])[m], np.asarray(theirs[key])[m],
                                       rtol=1e-5, err_msg=f"{where}/{key}")
    for key in ours:
        if key.startswith("_") or key in theirs or key in extra_ok:
            continue
        assert not mask_of(ours, key, n).any(), (where, key)


@needs_gymnasium
@pytest.mark.parametrize("record", [False, True])
@pytest.mark.parametrize("mode", MODES)
def test_cartpole_matches_sync_vector_env(mode, record):
    steps, limit = 150, 25
    ours_env = shoal.make_vec("CartPole-v1", N, autoreset_mode=mode, max_episode_steps=limit,
                              record_episode_statistics=record)
    starts = [[] for _ in range(N)]
    ours = run(ours_env, mode, steps, starts)

    def single(i):
        env = FedStart(gymnasium.make("CartPole-v1", max_episode_steps=limit), starts[i])
        return gymnasium.wrappers.RecordEpisodeStatistics(env) if record else env
    ref_env = gymnasium.vector.SyncVectorEnv([lambda i=i: single(i) for i in range(N)],
                                            autoreset_mode=gymnasium.vector.AutoresetMode(mode))
    theirs = run(ref_env, mode, steps)
    assert len(ours) == len(theirs)
    ends = 0
    # shoal's record_episode_statistics also writes "episode" at the top level in SameStep, as
    # gymnasium's vector RecordEpisodeStatistics wrapper does.
    extra = ("episode",) if mode == "SameStep" else ()
    for t, (o, r) in enumerate(zip(ours, theirs)):
        np.testing.assert_allclose(o[0], r[0], rtol=1e-4, atol=1e-5, err_msg=f"obs at {t}")
        if o[1] is not None:
            assert np.array_equal(o[1], r[1]), t
            assert np.array_equal(o[2], r[2]), t
            assert np.array_equal(o[3], r[3]), t
            ends += int(np.logical_or(o[2], o[3]).sum())
        compare_infos(o[4], r[4], N, f"call {t}", extra)
    assert ends > 30  # terminations and truncations both happened many times
    assert any(x[3] is not None and x[3].any() for x in ours)


# -- SameStep final_info, per env ---------------------------------------------------------------
def episodes(env_id, mode, steps, record, n=N):
    """Each env's ended episodes in order: (final obs, final infos, return, length), with the
    action a pure function of (env, episode, step in episode) so both modes play the same
    episodes although NextStep spends a step on each reset."""
    envs = shoal.make_vec(env_id, n, autoreset_mode=mode, max_episode_steps=15, seed=3,
                          record_episode_statistics=record)
    envs.reset(seed=3)
    k = np.zeros(n, dtype=np.int64)
    t = np.zeros(n, dtype=np.int64)
    pending = np.zeros(n, dtype=bool)
    ret = np.zeros(n)
    out = [[] for _ in range(n)]
    keys = envs._info_keys
    for _ in range(steps):
        a = (np.arange(n) * 5 + k * 11 + t * 3 + (t * t) // 7) % envs.single_action_space.n
        obs, rew, term, trunc, infos = envs.step(a)
        done = np.logical_or(term, trunc)
        for i in range(n):
            if pending[i]:  # NextStep's reset step
                pending[i], k[i], t[i], ret[i] = False, k[i] + 1, 0, 0.0
                continue
            t[i] += 1
            ret[i] += rew[i]
            if not done[i]:
                continue
            if mode == "SameStep":
                fi = infos["final_info"]
                assert fi["_" + keys[0]][i] if keys else True
                final = (infos["final_obs"][i], {key: fi[key][i] for key in keys})
                stats = fi["episode"] if record else None
            else:
                final = (obs[i], {key: infos[key][i] for key in keys})
                stats = infos["episode"] if record else None
            if record:
                assert stats["r"][i] == pytest.approx(ret[i], rel=1e-5)
                assert stats["l"][i] == t[i]
            out[i].append((np.array(final[0]), final[1], float(ret[i]), int(t[i])))
            if mode == "SameStep":
                k[i], t[i], ret[i] = k[i] + 1, 0, 0.0
            else:
                pending[i] = True
    return out


@pytest.mark.parametrize("record", [False, True])
@pytest.mark.parametrize("env_id", SHOAL_ENVS)
def test_same_step_final_info_holds_the_ended_episodes(env_id, record):
    same = episodes(env_id, "SameStep", 100, record)
    nxt = episodes(env_id, "NextStep", 100, record)
    compared = 0
    for i in range(N):
        for (o1, f1, r1, l1), (o2, f2, r2, l2) in zip(same[i], nxt[i]):
            assert np.array_equal(o1, o2) and f1 == f2 and (r1, l1) == (r2, l2), (i, f1, f2)
            compared += 1
    assert compared >= 3 * N


@pytest.mark.parametrize("record", [False, True])
@pytest.mark.parametrize("env_id", SHOAL_ENVS)
def test_same_step_final_info_structure(env_id, record):
    envs = shoal.make_vec(env_id, N, autoreset_mode="SameStep", max_episode_steps=4,
                          record_episode_statistics=record)
    _, infos = envs.reset(seed=0)
    assert "final_info" not in infos and "final_obs" not in infos  # a reset ends nothing
    want_keys = set(envs._info_keys) | ({"episode"} if record else set())
    length = np.zeros(N, dtype=np.int64)
    ended = 0
    for t in range(8):
        _, _, term, trunc, infos = envs.step(policy(N, t, envs.single_action_space.n))
        done = np.logical_or(term, trunc)
        length += 1
        fi = infos["final_info"]
        assert np.array_equal(infos["_final_info"], done)
        assert np.array_equal(infos["_final_obs"], done)
        assert {k for k in fi if not k.startswith("_")} == want_keys
        for key in want_keys:
            assert np.array_equal(fi["_" + key], done), key
        if record:
            assert set(fi["episode"]) == {"r", "l", "t", "_r", "_l", "_t"}
            assert np.array_equal(fi["episode"]["_r"], done)
            assert np.array_equal(fi["episode"]["l"][done], length[done])
        length[done] = 0
        ended += int(done.sum())
    assert ended >= N  # the time limit of 4 alone ends every env by step 4


def test_final_info_keeps_state_infos_of_the_ended_episode():
    """Monster Kong's `map` and `cause` are state, overwritten by the reset inside a SameStep
    step: final_info must hold the ended episode's values, as NextStep shows them."""
    def ends(mode):
        envs = shoal.make_vec("MonsterKong-v0", 64, autoreset_mode=mode, max_episode_steps=40,
                              seed=0)
        envs.reset(seed=0)
        for t in range(1, 200):
            _, _, term, trunc, infos = envs.step(policy(64, t, envs.single_action_space.n))
            done = np.logical_or(term, trunc)
            if done.any():
                src = infos["final_info"] if mode == "SameStep" else infos
                return done, {k: np.asarray(src[k])[done] for k in ("map", "cause")}
        raise AssertionError("no episode ended")
    d1, f1 = ends("SameStep")
    d2, f2 = ends("NextStep")
    assert np.array_equal(d1, d2)
    for key in f1:
        assert np.array_equal(f1[key], f2[key]), key
