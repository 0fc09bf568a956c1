#!/usr/bin/env python3
"""Two threads against one, quiet and beside a busy process, for every env and observation mode.

Runs `shoal bench --json` over each (env, config) at 16k and 64k envs with 1 and 2 threads,
once quiet (--load 0) and once with one competing busy process (--load 1), plus the 2-thread
static split (--fixed-threads) under load for comparison, and prints a Markdown table:
2 threads / 1 thread in the same run, quiet and loaded. docs/performance.md's "Two threads beside
another process" table comes from it:
    scripts/bench_load.py [--shoal build/release/apps/shoal] [--num-envs 16384 65536]
"""
import argparse
import json
import subprocess

CASES = [
    ("FishMaze-v0", {}),
    ("CartPole-v1", {}),
    ("MnistGame-v0", {"obs": "pixels"}),
    ("MnistGame-v0", {"obs": "index"}),
    ("MonsterKong-v0", {"obs": "grid", "action_repeat": 1}),
    ("MonsterKong-v0", {"obs": "symbolic"}),
    ("MonsterKong-v0", {"obs": "pixels", "action_repeat": 4}),
]


def bench(shoal, env, config, num_envs, threads, load, fixed=False, repetitions=5):
    cmd = [shoal, "bench", "--json", "--env", env, "--config", json.dumps(config),
           "--num-envs", *map(str, num_envs), "--threads", *map(str, threads),
           "--load", str(load), "--repetitions", str(repetitions)]
    if fixed:
        cmd.append("--fixed-threads")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return {(r["num_envs"], r["threads"]): r for r in map(json.loads, out.splitlines())}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--shoal", default="build/release/apps/shoal")
    p.add_argument("--num-envs", type=int, nargs="+", default=[16384, 65536])
    args = p.parse_args()
    print("| env | config | envs | quiet 1 t | quiet 2 t | 2 t / 1 t | loaded 1 t | loaded 2 t "
          "| 2 t / 1 t | on >1 t | loaded 2 t, static |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for env, config in CASES:
        quiet = bench(args.shoal, env, config, args.num_envs, [1, 2], 0)
        loaded = bench(args.shoal, env, config, args.num_envs, [1, 2], 1)
        static = bench(args.shoal, env, config, args.num_envs, [2], 1, fixed=True)
        for n in args.num_envs:
            q1, q2 = quiet[n, 1]["steps_per_s"], quiet[n, 2]["steps_per_s"]
            l1, l2 = loaded[n, 1]["steps_per_s"], loaded[n, 2]["steps_per_s"]
            print(f"| {env} | `{json.dumps(config) if config else ''}` | {n:,} | {q1 / 1e6:,.1f} M "
                  f"| {q2 / 1e6:,.1f} M | {q2 / q1:.2f} | {l1 / 1e6:,.1f} M | {l2 / 1e6:,.1f} M "
                  f"| {l2 / l1:.2f} | {loaded[n, 2]['several_share']:.2f} "
                  f"| {static[n, 2]['steps_per_s'] / 1e6:,.1f} M |", flush=True)


if __name__ == "__main__":
    main()
