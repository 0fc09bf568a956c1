"""Gymnasium-style vector environments over shoal's native batches.

`make_vec` returns a `VectorEnv` following Gymnasium 1.x's `VectorEnv` API. With gymnasium
importable it *is* a `gymnasium.vector.VectorEnv` with gymnasium's spaces; without it, the same
attributes with the stand-in spaces of `shoal.spaces`.

By default (`copy=True`, as in Gymnasium) `reset` and `step` return fresh arrays that no later
call changes: one memcpy per array and call, with the GIL released. `copy=False` opts into
zero-copy, read-only views of the engine's buffers instead: the same arrays every call,
overwritten in place by the next `step`/`reset`, so copy what you keep. Either kind stays valid
after `close()` (a view keeps the engine's memory alive until the view itself is dropped).
Rewards are float32 (the engine's type).
"""

import dataclasses
import json
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _shoal

try:  # pragma: no cover - depends on the environment
    import gymnasium as _gym
    from gymnasium import spaces as _spaces
    from gymnasium.vector import VectorEnv as _Base
    try:
        from gymnasium.vector import AutoresetMode as _GymAutoresetMode
    except ImportError:
        _GymAutoresetMode = None
except ImportError:
    _gym = None
    from . import spaces as _spaces
    _Base = object
    _GymAutoresetMode = None

try:  # pragma: no cover - depends on the environment
    from gymnasium.envs.registration import EnvSpec
except ImportError:
    @dataclasses.dataclass
    class EnvSpec:  # type: ignore[no-redef]
        """The fields of gymnasium's EnvSpec that describe a vector env, for when gymnasium
        (or only a stand-in of it) is what is importable."""
        id: str
        entry_point: Optional[str] = None
        max_episode_steps: Optional[int] = None
        kwargs: Dict[str, Any] = dataclasses.field(default_factory=dict)
        vector_entry_point: Optional[str] = None

_MODES = {"nextstep": "NextStep", "next_step": "NextStep", "samestep": "SameStep",
          "same_step": "SameStep", "disabled": "Disabled"}


def _mode_name(mode):
    """Accepts "NextStep"/"SameStep"/"Disabled" (any case, snake case) or an AutoresetMode."""
    value = getattr(mode, "value", mode)
    if not isinstance(value, str) or value.replace("-", "_").lower() not in _MODES:
        raise ValueError(f"autoreset_mode {mode!r}, expected NextStep, SameStep or Disabled")
    return _MODES[value.replace("-", "_").lower()]


def _single_observation_space(spec):
    dtype, shape = np.dtype(spec["obs_dtype"]), tuple(spec["obs_shape"])
    if shape == () and np.issubdtype(dtype, np.integer):
        return _spaces.Discrete(int(spec["obs_high"] - spec["obs_low"] + 1), start=int(spec["obs_low"]))
    low = np.array(spec["obs_low_elems"] or spec["obs_low"], dtype=np.float64)
    high = np.array(spec["obs_high_elems"] or spec["obs_high"], dtype=np.float64)
    low = np.broadcast_to(low.reshape(shape) if low.size > 1 else low, shape)
    high = np.broadcast_to(high.reshape(shape) if high.size > 1 else high, shape)
    return _spaces.Box(low.astype(dtype), high.astype(dtype), shape=shape, dtype=dtype)


def _batched(space, n):
    if isinstance(space, _spaces.Discrete):
        return _spaces.MultiDiscrete(np.full(n, space.n, dtype=np.int64))
    low = np.broadcast_to(space.low, (n,) + space.shape)
    high = np.broadcast_to(space.high, (n,) + space.shape)
    return _spaces.Box(low, high, shape=(n,) + space.shape, dtype=space.dtype)


_SEED_RANGE = "a seed is an integer in [0, 2**64)"


def _check_seed(seed, what="seed"):
    """An int (or numpy integer) in [0, 2**64), returned as a Python int."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"{what} = {seed!r}: {_SEED_RANGE}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"{what} = {seed}: {_SEED_RANGE}")
    return int(seed)


# make_vec's options and their defaults: a spec's kwargs hold the ones a call changed, as
# gymnasium.make_vec's spec holds the kwargs of its call.
_OPTION_DEFAULTS = {"seed": None, "autoreset_mode": "NextStep", "num_threads": 2, "chunk": 0,
                    "record_episode_statistics": False, "copy": True}


class VectorEnv(_Base):
    """A batch of `num_envs` envs of one type, stepped together in C++ (see make_vec).

    Attributes beside Gymnasium's: env_id, config (every config key with its effective value)
    and max_episode_steps, the agent step on which an episode is truncated (for Monster Kong's
    frame limit the step that plays its last frame: 501 for the reference preset). spec is an
    EnvSpec (gymnasium's when importable) with id "shoal/<env_id>", that max_episode_steps and
    the call's kwargs, so gymnasium.make_vec(envs.spec) makes the same batch again.
    """

    def __init__(self, env_id: str, num_envs: int, *, seed: Optional[int] = None,
                 autoreset_mode: Any = "NextStep", num_threads: int = 2, chunk: int = 0,
                 record_episode_statistics: bool = False, copy: bool = True,
                 **config: Any) -> None:
        mode = _mode_name(autoreset_mode)
        if seed is not None:
            seed = _check_seed(seed)
        self._native = _shoal.BatchEnv(env_id, int(num_envs), mode, int(num_threads),
                                       int(chunk), json.dumps(config))
        spec = self._native.spec
        self.env_id = env_id
        self.num_envs = int(num_envs)
        self.single_observation_space = _single_observation_space(spec)
        self.single_action_space = _spaces.Discrete(spec["num_actions"])
        self.observation_space = _batched(self.single_observation_space, self.num_envs)
        self.action_space = _spaces.MultiDiscrete(
            np.full(self.num_envs, spec["num_actions"], dtype=np.int64))
        self.metadata = {"autoreset_mode": _GymAutoresetMode(mode) if _GymAutoresetMode else mode}
        self.render_mode = None
        self.closed = False
        self.config = spec["config"]
        self.max_episode_steps = int(spec["max_episode_steps"])
        options = {"seed": seed, "autoreset_mode": autoreset_mode, "num_threads": num_threads,
                   "chunk": chunk, "record_episode_statistics": record_episode_statistics,
                   "copy": copy}
        kwargs = {"env_id": env_id, "num_envs": self.num_envs,
                  "vectorization_mode": "vector_entry_point",
                  **{k: v for k, v in options.items() if v != _OPTION_DEFAULTS[k]}, **config}
        self.spec = EnvSpec(id=f"shoal/{env_id}", vector_entry_point="shoal.vector:make_vec",
                            max_episode_steps=self.max_episode_steps, kwargs=kwargs)
        self._mode = mode
        self._copy = bool(copy)
        self._record = bool(record_episode_statistics)
        self._seed = seed
        self._was_reset = False
        # Zero-copy views are made once and held here, not by the native object: a cache there
        # would be a cycle (views -> native -> views) that Python's collector cannot see.
        self._views = None if self._copy else self._native.views()
        self._info_keys = list(spec["info_keys"])
        self._output_keys = list(spec["outputs"])
        self._all_envs = np.ones(self.num_envs, dtype=np.bool_)
        self._all_envs.flags.writeable = False
        self._episode_start = np.zeros(self.num_envs)

    # -- Gymnasium VectorEnv API ------------------------------------------------------------
    def reset(self, *, seed: Any = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Resets every env, or with options={"reset_mask": mask} only the masked ones, as
        gymnasium's SyncVectorEnv does: an int seed gives env i the seed seed + i, a list one
        seed per env (None keeps that env's own stream), no seed continues every env's own
        stream. Unmasked envs keep their state and episode. Returns (obs, infos)."""
        self._check_open()
        mask = None if options is None else options.get("reset_mask")
        seeds = self._seed_arg(seed)  # validated before anything is reset
        now = time.perf_counter()
        if mask is not None:
            mask = self._check_mask(mask)
            if not self._was_reset:
                raise ValueError("reset with a reset_mask before the first reset: reset every "
                                 "env once (reset(seed=...)) first")
            if seeds is None:
                self._native.reset_masked(mask)
            elif isinstance(seeds, int):
                self._native.reset_masked_seed(mask, seeds)
            else:
                self._native.reset_masked_seeds(mask, *seeds)
            self._episode_start[mask] = now
        else:
            if seeds is None and self._was_reset:
                # No new seed: every env starts its next episode in its own stream.
                self._native.reset_masked(self._all_envs)
            elif seeds is None or isinstance(seeds, int):
                if seeds is None:
                    seeds = self._seed if self._seed is not None else int(
                        np.random.SeedSequence().entropy % (1 << 63))
                self._native.reset_seed(seeds)
            else:
                values, given = seeds
                if not given.all() and self._was_reset:
                    self._native.reset_masked_seeds(self._all_envs, values, given)
                else:
                    # First reset: an env without a seed has no stream yet; it gets base + i.
                    base = self._seed if self._seed is not None else int(
                        np.random.SeedSequence().entropy % (1 << 63))
                    fill = (np.uint64(base) + np.arange(self.num_envs, dtype=np.uint64))
                    self._native.reset_seeds(np.where(given, values, fill))
            self._episode_start[:] = now
            self._was_reset = True
        v = self._result()
        # The infos' masks are copies: the caller's mask may change after the call.
        valid = None if mask is None else mask.copy()
        return v["obs"], self._infos(v, reset=True, reset_mask=valid)

    def step(self, actions: Any
             ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """Steps every env with an int array of shape (num_envs,). Returns (obs, rewards,
        terminations, truncations, infos)."""
        self._check_open()
        self._native.step(np.asarray(actions))
        v = self._result()
        return v["obs"], v["reward"], v["terminated"], v["truncated"], self._infos(v)

    def close(self, **kwargs: Any) -> None:
        """Drops the engine. Arrays already returned stay valid (copies own their memory; a
        zero-copy view keeps the engine's buffers alive until the view is dropped)."""
        self.closed = True
        self._native = None
        self._views = None

    @property
    def unwrapped(self):
        return self

    @property
    def spec(self):
        """How this batch was made: an EnvSpec with id, max_episode_steps and kwargs."""
        return self._spec

    @spec.setter
    def spec(self, value):
        # gymnasium.make_vec assigns the registry's spec with its call's kwargs. shoal registers
        # no max_episode_steps (the limit depends on the config: Monster Kong's on its action
        # repeat and frame limit), so the registry's is None; the batch's own limit is the one
        # that applies.
        if value is not None and getattr(value, "max_episode_steps", None) is None:
            value = dataclasses.replace(value, max_episode_steps=self.max_episode_steps)
        self._spec = value

    @property
    def np_random_seed(self):
        return self._seed

    # -- helpers -------------------------------------------------------------------------------
    def _check_open(self):
        if self.closed:
            raise RuntimeError(f"{self.env_id}: the vector env is closed")

    def _check_mask(self, mask):
        """reset_mask as gymnasium requires it: a 1-D numpy bool array of length num_envs."""
        want = f"a 1-D numpy bool array of shape ({self.num_envs},)"
        if not isinstance(mask, np.ndarray):
            raise ValueError(f"reset_mask must be {want}, got {type(mask).__name__}")
        if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
            raise ValueError(f"reset_mask must be {want}, got shape {mask.shape} "
                             f"dtype {mask.dtype}")
        return np.ascontiguousarray(mask)

    def _seed_arg(self, seed):
        """None, a checked int, or (uint64 seeds, bool given) for a list with None entries."""
        if seed is None:
            return None
        if np.ndim(seed) == 0:
            return _check_seed(seed)
        if len(seed) != self.num_envs:
            raise ValueError(f"seed list has length {len(seed)}, expected num_envs = "
                             f"{self.num_envs} (one seed or None per env)")
        given = np.array([s is not None for s in seed], dtype=np.bool_)
        values = np.array([0 if s is None else _check_seed(s, f"seed[{i}]")
                           for i, s in enumerate(seed)], dtype=np.uint64)
        return values, given

    # The arrays of the last call: fresh copies (default), or the engine's views (copy=False).
    def _result(self):
        if self._copy:
            return self._native.snapshot(self._record)
        return self._views

    # infos as Gymnasium vector envs write them: a value array per key plus a "_key" bool mask
    # of the envs it is valid for. The env's own infos (e.g. the fish maze's running "errors",
    # the MNIST game's true digit) and outputs (the MNIST goal image) are valid for every env
    # (after a masked reset: for the reset ones); on the step an episode ends they hold that
    # episode's final values. SameStep adds final_obs and final_info (the ended episodes' last
    # infos), each with its mask; episode statistics come with record_episode_statistics.
    def _infos(self, v, reset=False, reset_mask=None):
        valid = self._all_envs if reset_mask is None else reset_mask
        infos = {}
        for key in self._info_keys:
            infos[key] = v["info"][key]
            infos["_" + key] = valid
        for key in self._output_keys:
            infos[key] = v["outputs"][key]
            infos["_" + key] = valid
        # A reset ends no episode: no final_* and no episode statistics.
        if reset or not (self._record or self._mode == "SameStep"):
            return infos
        done = np.logical_or(v["terminated"], v["truncated"])
        if self._record:
            now = time.perf_counter()
            # With a "_r"/"_l"/"_t" mask each, as SyncVectorEnv nests the infos of its envs.
            episode = {"r": np.where(done, v["episode_return"], 0.0),
                       "l": np.where(done, v["episode_length"], 0),
                       "t": np.where(done, np.round(now - self._episode_start, 6), 0.0),
                       "_r": done, "_l": done, "_t": done}
            infos["episode"], infos["_episode"] = episode, done
            # Envs that ended start their next episode clock now (NextStep resets on the next
            # step, which is close enough for wall-clock statistics).
            self._episode_start[done] = now
        if self._mode == "SameStep":
            final_mask = v["final_mask"]
            infos["final_obs"], infos["_final_obs"] = v["final_obs"], final_mask
            final_info = {}
            for key in self._info_keys:
                final_info[key], final_info["_" + key] = v["final_info"][key], final_mask
            if self._record:
                final_info["episode"], final_info["_episode"] = episode, final_mask
            infos["final_info"], infos["_final_info"] = final_info, final_mask
        return infos


def make_vec(env_id: str, num_envs: int, *, seed: Optional[int] = None,
             autoreset_mode: Any = "NextStep", num_threads: int = 2, **kwargs: Any) -> VectorEnv:
    """A Gymnasium-style vector env of `num_envs` copies of `env_id` (shoal.registered_envs()).

    seed: the base seed of the first reset (env i gets seed + i); autoreset_mode: "NextStep"
    (the default), "SameStep" or "Disabled" (or a gymnasium AutoresetMode); num_threads: an upper
    bound, a step runs on one thread while that measures faster. Other keyword arguments are
    chunk, record_episode_statistics (False), copy (True, the default: fresh arrays; False:
    zero-copy views, see the module docstring) and the env's config keys, e.g.
    max_episode_steps=500 or map="..." (the env's page under docs/ lists them). Bad values
    raise ValueError naming the value and what was expected."""
    return VectorEnv(env_id, num_envs, seed=seed, autoreset_mode=autoreset_mode,
                     num_threads=num_threads, **kwargs)


class AsyncVectorEnv:
    """EnvPool-style asynchronous stepping: `send(actions, env_ids)` returns at once, `recv()`
    returns the next `batch_size` results with `info["env_id"]`.

    The envs are split into num_envs / batch_size groups of consecutive ids, each its own native
    batch with seeds seed + first id + i (the same runs as one batch with `seed`, since an env's
    stream depends on its seed alone). A background thread steps groups in the order they were
    sent, with the GIL released, so the caller's own work overlaps the stepping. Results are
    copies (the groups run with copy=True): a group's buffers are reused by its next step.
    `close()` (or dropping the last reference) stops the thread and frees the groups.
    """

    def __init__(self, env_id, num_envs, batch_size, *, seed=0, num_threads=2, **config):
        if batch_size <= 0 or num_envs % batch_size != 0:
            raise ValueError(f"batch_size {batch_size} must divide num_envs {num_envs}")
        self.num_envs, self.batch_size = int(num_envs), int(batch_size)
        config.pop("copy", None)
        self._groups = [VectorEnv(env_id, batch_size, num_threads=num_threads, copy=True,
                                  **config) for _ in range(num_envs // batch_size)]
        self._seed = int(seed)
        self._pool = ThreadPoolExecutor(max_workers=1)
        self._pending = []
        self.single_observation_space = self._groups[0].single_observation_space
        self.single_action_space = self._groups[0].single_action_space

    def async_reset(self):
        """Resets every group; their reset observations become the first results of recv()."""
        for g, env in enumerate(self._groups):
            self._pending.append(self._pool.submit(self._reset_group, g, env))

    def _reset_group(self, g, env):
        obs, _ = env.reset(seed=self._seed + g * self.batch_size)
        n = self.batch_size
        return (obs, np.zeros(n, np.float32), np.zeros(n, bool), np.zeros(n, bool),
                {"env_id": np.arange(g * n, (g + 1) * n)})

    def send(self, actions, env_ids):
        """Queues one step of the group holding env_ids (one whole group, as recv returned it)."""
        env_ids = np.asarray(env_ids)
        g = int(env_ids[0]) // self.batch_size if env_ids.size else -1
        expected = np.arange(g * self.batch_size, (g + 1) * self.batch_size)
        if env_ids.shape != expected.shape or not np.array_equal(env_ids, expected):
            raise ValueError("env_ids must be one group of consecutive ids as returned by recv, "
                             f"e.g. {expected[:3].tolist()}...; got {env_ids[:3].tolist()}...")
        actions = np.array(actions, copy=True)
        self._pending.append(self._pool.submit(self._step_group, g, actions))

    def _step_group(self, g, actions):
        obs, rew, term, trunc, info = self._groups[g].step(actions)
        info["env_id"] = np.arange(g * self.batch_size, (g + 1) * self.batch_size)
        return obs, rew, term, trunc, info

    def recv(self):
        """The oldest pending result: (obs, rewards, terminations, truncations, infos)."""
        if not self._pending:
            raise RuntimeError("recv() with nothing sent: call async_reset() or send() first")
        return self._pending.pop(0).result()

    def close(self):
        """Waits for the queued work, stops the thread and closes every group."""
        self._pool.shutdown(wait=True)
        self._pending = []
        for env in self._groups:
            env.close()

    def __del__(self):
        # Not closed by the caller: stop the worker thread without waiting for it.
        pool = getattr(self, "_pool", None)
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)


def make_async(env_id: str, num_envs: int, batch_size: int, **kwargs: Any) -> AsyncVectorEnv:
    """An EnvPool-style AsyncVectorEnv (see its docstring)."""
    return AsyncVectorEnv(env_id, num_envs, batch_size, **kwargs)
