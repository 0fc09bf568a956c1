"""The perf gate's Python step driver (docs/perf_gate.md): the path a Gymnasium user's
`envs.step(actions)` takes, from the Python wrapper (python/shoal/vector.py) through the binding
(python/module.cpp) into the kernel and back to fresh numpy arrays and infos.

    python3 gate_python_step.py ENV NUM_ENVS STEPS

resets a vector env, takes 5 steps, then STEPS steps with the benchmark's hashed actions, and
prints one JSON line with a hash of the final observations and rewards. A Python process cannot
send callgrind's start/stop requests, so the gate runs this twice under callgrind, with STEPS and
with STEPS plus the case's steps, and counts the difference: start-up and imports cancel out.
"""

import hashlib
import json
import sys

import numpy as np

import shoal


def hashed_actions(num_envs, t, n):
    """The benchmark policy (bench/throughput.h bench_action), as tests/python/conftest.py has it."""
    i = np.arange(num_envs, dtype=np.uint32)
    x = (i * np.uint32(0x9E3779B9)) ^ np.uint32((t * 0x85EBCA6B) & 0xFFFFFFFF)
    x ^= x >> np.uint32(16)
    x *= np.uint32(0x7FEB352D)
    x ^= x >> np.uint32(15)
    x *= np.uint32(0x846CA68B)
    x ^= x >> np.uint32(16)
    return (((x >> np.uint32(16)).astype(np.uint64) * n) >> np.uint64(16)).astype(np.int32)


def main():
    env_id, num_envs, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    envs = shoal.make_vec(env_id, num_envs, seed=1, num_threads=1)
    envs.reset(seed=1)
    n = envs.single_action_space.n
    # A fixed pool of actions, made before the loop whatever STEPS is, so that the difference
    # between two runs is the step path only.
    pool = [hashed_actions(num_envs, t, n) for t in range(16)]
    for t in range(5):
        envs.step(pool[t])
    obs = rew = None
    for t in range(steps):
        obs, rew, _, _, _ = envs.step(pool[t % 16])
    digest = hashlib.sha256()
    if obs is not None:
        digest.update(np.ascontiguousarray(obs).tobytes())
        digest.update(np.ascontiguousarray(rew).tobytes())
    print(json.dumps({"env": env_id, "num_envs": num_envs, "steps": steps,
                      "hash": digest.hexdigest()[:16]}))


if __name__ == "__main__":
    main()
