#!/usr/bin/env python3
"""End-to-end steps/s through the Python module, random actions drawn in numpy each step.

    PYTHONPATH=build/release/python python3 bench/python_throughput.py [--env ID] [--num-envs N]

Prints one JSON object per (env, num_envs, threads): the median env-steps/s of the repetitions.
"""

import argparse
import json
import statistics
import time

import numpy as np

import shoal


def bench(env_id, num_envs, threads, seconds, repetitions, config):
    envs = shoal.make_vec(env_id, num_envs, seed=0, num_threads=threads, **config)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    n = envs.single_action_space.n

    def steps(k):
        for _ in range(k):
            envs.step(rng.integers(0, n, num_envs, dtype=np.int32))

    k = 1
    while True:  # size a repetition to about `seconds`
        t0 = time.perf_counter()
        steps(k)
        dt = time.perf_counter() - t0
        if dt > 0.05:
            k = max(1, int(k * seconds / dt))
            break
        k *= 2
    rates = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        steps(k)
        rates.append(k * num_envs / (time.perf_counter() - t0))
    return statistics.median(rates)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", nargs="*", default=["CartPole-v1", "FishMaze-v0"])
    p.add_argument("--num-envs", nargs="*", type=int, default=[8192, 16384])
    p.add_argument("--threads", nargs="*", type=int, default=[2])
    p.add_argument("--seconds", type=float, default=0.5)
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--config", default="{}", help="env config as JSON")
    a = p.parse_args()
    for env_id in a.env:
        for n in a.num_envs:
            for t in a.threads:
                rate = bench(env_id, n, t, a.seconds, a.repetitions, json.loads(a.config))
                print(json.dumps({"env": env_id, "num_envs": n, "threads": t,
                                  "steps_per_s": rate, "path": "python"}), flush=True)


if __name__ == "__main__":
    main()
