#!/usr/bin/env python3
"""How the generalization agents' evaluation episodes end, at action repeat 4 and 1
(docs/generalization.md, "Repeat 1: short of time, not of jumps").

A policy trained at action repeat 4 is also scored at the curriculum paper's inference repeat 1
with the same 500-action cap, so it has a quarter of the game frames. This runs
`shoal a3c eval` on each checkpoint, on the shipped target map and on the 500 test levels, in
three settings: repeat 4 with 500 actions (the training protocol), repeat 1 with 500 actions
(the paper's), and repeat 1 with 2,000 actions (the same 2,000 frames as repeat 4), and writes
one CSV row per (checkpoint, set, setting) with the episodes won, burnt by fire, caught by a
monster and cut by the time limit. Only the standard library.

A checkpoint kept by an `a3c_generalize` sweep (STORE/experts/<run id>.ckpt or
<run id>.selected.ckpt) is evaluated on its record's episodes (seeds 3,000,000,000 + the run's
seed, as the sweep scores them), and the settings the record has (repeat 4 and 1 at 500 actions)
are checked against it: a difference is an error. Other checkpoints use `a3c eval`'s seeds.

SETTINGS="1:500:4,1:2000:4" replaces the three settings by others, as repeat:cap:stride, where
stride is the evaluation's `eval_stack_every` (1 = the env's own frame stack; 4 at repeat 1 shows
the frames of repeat 4 to a policy that acts every frame). The CSV has a stack_every column.

    scripts/kong_episode_ends.py OUT.csv CHECKPOINT [CHECKPOINT ...]
    SHOAL=build/shoal EPISODES=500 scripts/kong_episode_ends.py ...
"""
import csv
import json
import os
import re
import subprocess
import sys

SETS = {
    "target": {"maps": ["monster_kong/target.csv"]},
    "test": {"levels": {"family": "target", "start": 0, "count": 500}},
}
SETTINGS = [(4, 500, 1), (1, 500, 1), (1, 2000, 1)]  # (action repeat, action cap, stack stride)
EVAL_SEED = 3_000_000_000  # the sweeps' first evaluation seed (sweep/a3c_runner.h)
WON = re.compile(r"^(\d+) of (\d+) episodes won \(([0-9.]+)\), mean length ([0-9.]+) actions")
ENDS = re.compile(r"^ends: (\d+) won, (\d+) fire, (\d+) monster, (\d+) other losses, "
                  r"(\d+) time limit")


def stored_run(checkpoint):
    """The record's success by set and repeat and its seed, for a sweep's kept checkpoint."""
    store = os.path.dirname(os.path.dirname(os.path.abspath(checkpoint)))
    name = os.path.basename(checkpoint)
    run_id = name.split(".")[0]
    path = os.path.join(store, "runs", run_id + ".json")
    if not os.path.exists(path):
        return None, None
    with open(path) as f:
        record = json.load(f)
    metrics = record["metrics"]
    if ".selected." in name:
        if not isinstance(metrics.get("selected"), dict):
            sys.exit(f"{checkpoint}: its record {path} has no selected parameters")
        return record["seed"], metrics["selected"]["success"]
    return record["seed"], metrics["success"]


def settings():
    text = os.environ.get("SETTINGS")
    if not text:
        return SETTINGS
    try:
        out = [tuple(int(x) for x in item.split(":")) for item in text.split(",")]
    except ValueError:
        out = []
    if not out or any(len(t) != 3 or min(t) < 1 for t in out):
        sys.exit(f"SETTINGS={text!r}: expected repeat:cap:stride items, e.g. 1:500:4,1:2000:4")
    return out


def evaluate(shoal, checkpoint, episodes, env, repeat, cap, stride, seed):
    config = {"eval_action_repeat": repeat, "eval_max_episode_steps": cap, "env": env}
    if stride != 1:
        config["eval_stack_every"] = stride
    seed_arg = [] if seed is None else ["--seed", str(EVAL_SEED + seed)]
    out = subprocess.run([shoal, "a3c", "eval", checkpoint, "--episodes", str(episodes),
                          "--config", json.dumps(config)] + seed_arg,
                         check=True, capture_output=True, text=True).stdout
    won = ends = None
    for line in out.splitlines():
        won = won or WON.match(line)
        ends = ends or ENDS.match(line)
    if not won or not ends:
        sys.exit(f"unexpected output of shoal a3c eval {checkpoint}:\n{out}")
    return int(won.group(2)), float(won.group(4)), [int(x) for x in ends.groups()]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    shoal = os.environ.get("SHOAL", "build/shoal")
    episodes = int(os.environ.get("EPISODES", "500"))
    rows = []
    for checkpoint in sys.argv[2:]:
        seed, recorded = stored_run(checkpoint)
        for name, env in SETS.items():
            for repeat, cap, stride in settings():
                n, length, (won, fire, monster, other, limit) = evaluate(
                    shoal, checkpoint, episodes, env, repeat, cap, stride, seed)
                if recorded is not None and cap == 500 and n == 500 and stride == 1:
                    want = recorded[name][f"r{repeat}"]
                    if abs(won / n - want) > 1e-9:
                        sys.exit(f"{checkpoint} {name} repeat {repeat}: {won / n} won, its "
                                 f"record says {want}")
                rows.append({"checkpoint": checkpoint, "seed": seed, "set": name, "repeat": repeat,
                             "cap": cap, "stack_every": stride, "episodes": n, "won": won, "fire": fire,
                             "monster": monster, "other": other, "time_limit": limit,
                             "mean_length": f"{length:.1f}"})
                print(f"{os.path.basename(checkpoint)} {name} repeat {repeat} cap {cap} "
                      f"stride {stride}: "
                      f"won {won / n:.3f} fire {fire / n:.3f} monster {monster / n:.3f} "
                      f"time {limit / n:.3f}", flush=True)
    with open(sys.argv[1], "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
