#!/usr/bin/env python3
"""End-to-end steps/s through the Python module, random actions drawn in numpy each step.

    PYTHONPATH=build/release/python python3 bench/python_throughput.py [--env ID] [--num-envs N]
        [--copy true false] [--peer]

Prints one JSON object per (env, num_envs, threads, copy): the median env-steps/s of the
repetitions. copy=true is the default of make_vec (fresh arrays each call), copy=false the
zero-copy views. With --peer (and gymnasium importable: PYTHONPATH=$SHOAL_GYMNASIUM_PATH:...), each
CartPole-v1 size is also run through Gymnasium's own numpy CartPoleVectorEnv with the same
action draws, and the ratios of shoal's default (copy=true, per thread count) to it are
printed from the same run.
"""

import argparse
import json
import statistics
import time

import numpy as np

import shoal


def rate(step, num_envs, seconds, repetitions):
    """Median env-steps/s of `repetitions` runs of about `seconds` each."""
    k = 1
    while True:  # size a repetition to about `seconds`
        t0 = time.perf_counter()
        for _ in range(k):
            step()
        dt = time.perf_counter() - t0
        if dt > 0.05:
            k = max(1, int(k * seconds / dt))
            break
        k *= 2
    rates = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        for _ in range(k):
            step()
        rates.append(k * num_envs / (time.perf_counter() - t0))
    return statistics.median(rates)


def bench_shoal(env_id, num_envs, threads, copy, seconds, repetitions, config):
    envs = shoal.make_vec(env_id, num_envs, seed=0, num_threads=threads, copy=copy, **config)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    n = envs.single_action_space.n
    result = rate(lambda: envs.step(rng.integers(0, n, num_envs, dtype=np.int32)), num_envs,
                  seconds, repetitions)
    envs.close()
    return result


def bench_gymnasium_cartpole(num_envs, seconds, repetitions):
    """Gymnasium's numpy CartPoleVectorEnv (one process, numpy-vectorised), same action draws."""
    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv
    envs = CartPoleVectorEnv(num_envs=num_envs)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    result = rate(lambda: envs.step(rng.integers(0, 2, num_envs, dtype=np.int32)), num_envs,
                  seconds, repetitions)
    envs.close()
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", nargs="*", default=["CartPole-v1", "FishMaze-v0"])
    p.add_argument("--num-envs", nargs="*", type=int, default=[8192, 16384])
    p.add_argument("--threads", nargs="*", type=int, default=[2])
    p.add_argument("--copy", nargs="*", default=["true", "false"], choices=["true", "false"])
    p.add_argument("--peer", action="store_true",
                   help="also run Gymnasium's CartPoleVectorEnv for each CartPole-v1 size")
    p.add_argument("--seconds", type=float, default=0.5)
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--config", default="{}", help="env config as JSON")
    a = p.parse_args()
    for env_id in a.env:
        for n in a.num_envs:
            default_rate = {}  # threads -> copy=true rate
            for t in a.threads:
                for copy in a.copy:
                    r = bench_shoal(env_id, n, t, copy == "true", a.seconds, a.repetitions,
                                    json.loads(a.config))
                    if copy == "true":
                        default_rate[t] = r
                    print(json.dumps({"env": env_id, "num_envs": n, "threads": t,
                                      "copy": copy == "true", "steps_per_s": r,
                                      "path": "python"}), flush=True)
            if a.peer and env_id == "CartPole-v1":
                peer = bench_gymnasium_cartpole(n, a.seconds, a.repetitions)
                line = {"env": env_id, "num_envs": n, "steps_per_s": peer,
                        "path": "gymnasium CartPoleVectorEnv"}
                # shoal's default (copy=true) over the peer, per shoal thread count.
                line["shoal_copy_true_ratio"] = {str(t): r / peer for t, r in default_rate.items()}
                print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
