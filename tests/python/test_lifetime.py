"""A closed env gives its memory back; arrays a caller still holds stay valid after close()."""

import gc
import threading
import weakref

import numpy as np
import pytest

import shoal


def rss_bytes():
    """Resident set size of this process (Linux /proc)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
    except OSError:
        pytest.skip("needs /proc/self/statm")
    import os
    return pages * os.sysconf("SC_PAGE_SIZE")


def use(envs, steps=3):
    """What a hyper-parameter search does with an env before it drops it."""
    envs.reset(seed=0)
    n = envs.num_envs
    for t in range(steps):
        envs.step(np.full(n, t % envs.single_action_space.n, dtype=np.int32))


@pytest.mark.parametrize("copy", [True, False])
@pytest.mark.parametrize("mode", ["NextStep", "SameStep", "Disabled"])
def test_closed_env_is_collected(copy, mode):
    envs = shoal.make_vec("FishMaze-v0", 64, autoreset_mode=mode, copy=copy,
                          record_episode_statistics=True)
    use(envs)
    env_ref, native_ref = weakref.ref(envs), weakref.ref(envs._native)
    envs.close()
    del envs
    gc.collect()
    assert env_ref() is None
    # The native batch is what leaked: its cached views kept it alive through a cycle that
    # Python's collector cannot see.
    assert native_ref() is None


def test_async_env_is_collected_and_its_thread_stops():
    before = threading.active_count()
    envs = shoal.make_async("FishMaze-v0", 64, 16, seed=0)
    envs.async_reset()
    for _ in range(4):
        _, _, _, _, info = envs.recv()
        envs.send(np.zeros(16, dtype=np.int32), info["env_id"])
    refs = [weakref.ref(envs)] + [weakref.ref(g._native) for g in envs._groups]
    envs.close()
    del envs, info
    gc.collect()
    assert all(r() is None for r in refs)
    assert threading.active_count() == before
    # Dropped without close(): the worker thread still ends.
    envs = shoal.make_async("FishMaze-v0", 32, 16, seed=0)
    envs.async_reset()
    envs.recv()
    del envs
    gc.collect()
    for t in threading.enumerate():
        if t is not threading.current_thread() and t.name.startswith("ThreadPoolExecutor"):
            t.join(timeout=5)
    assert threading.active_count() == before


@pytest.mark.parametrize("env_id, num_envs, cycles, config", [
    ("FishMaze-v0", 65536, 300, {}),
    ("MonsterKong-v0", 256, 60, {}),
    ("CartPole-v1", 16384, 60, {"autoreset_mode": "SameStep", "copy": False}),
])
def test_rss_stays_flat_over_make_close_cycles(env_id, num_envs, cycles, config):
    def cycle():
        envs = shoal.make_vec(env_id, num_envs, seed=0, **config)
        use(envs)
        envs.close()
        del envs
        gc.collect()

    # The size of one env, measured as the growth of holding one; the tolerance is a few envs
    # (allocator slack), while the leak kept every env: `cycles` of them.
    for _ in range(5):
        cycle()
    base = rss_bytes()
    held = shoal.make_vec(env_id, num_envs, seed=0, **config)
    use(held)
    env_bytes = max(rss_bytes() - base, 256 * 1024)
    held.close()
    del held
    gc.collect()
    start = rss_bytes()
    for _ in range(cycles):
        cycle()
    grown = rss_bytes() - start
    assert grown < 4 * env_bytes, (f"{env_id}: RSS grew {grown / 1e6:.1f} MB over {cycles} "
                                   f"make/close cycles; one env is {env_bytes / 1e6:.2f} MB")


@pytest.mark.parametrize("copy", [True, False])
def test_held_arrays_stay_valid_after_close(copy):
    envs = shoal.make_vec("CartPole-v1", 1024, seed=3, copy=copy, autoreset_mode="SameStep")
    obs, _ = envs.reset(seed=3)
    obs, rew, term, trunc, info = envs.step(np.ones(1024, dtype=np.int32))
    want = [np.array(a) for a in (obs, rew, term, trunc, info["final_obs"])]
    envs.close()
    del envs
    gc.collect()
    # Churn the allocator so that freed engine memory would be reused and overwritten.
    junk = [shoal.make_vec("CartPole-v1", 1024, seed=9) for _ in range(4)]
    for j in junk:
        use(j)
    for got, expected in zip((obs, rew, term, trunc, info["final_obs"]), want):
        assert np.array_equal(got, expected)


def test_closed_env_refuses_calls():
    envs = shoal.make_vec("FishMaze-v0", 4)
    envs.reset(seed=0)
    envs.close()
    with pytest.raises(RuntimeError, match="closed"):
        envs.step(np.zeros(4, dtype=np.int32))
    with pytest.raises(RuntimeError, match="closed"):
        envs.reset(seed=0)
