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
SETTINGS = [(4, 500), (1, 500), (1, 2000)]  # (action repeat, action cap)
WON = re.compile(r"^(\d+) of (\d+) episodes won \(([0-9.]+)\), mean length ([0-9.]+) actions")
ENDS = re.compile(r"^ends: (\d+) won, (\d+) fire, (\d+) monster, (\d+) other losses, "
                  r"(\d+) time limit")


def evaluate(shoal, checkpoint, episodes, env, repeat, cap):
    config = {"eval_action_repeat": repeat, "eval_max_episode_steps": cap, "env": env}
    out = subprocess.run([shoal, "a3c", "eval", checkpoint, "--episodes", str(episodes),
                          "--config", json.dumps(config)],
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
        for name, env in SETS.items():
            for repeat, cap in SETTINGS:
                n, length, (won, fire, monster, other, limit) = evaluate(
                    shoal, checkpoint, episodes, env, repeat, cap)
                rows.append({"checkpoint": checkpoint, "set": name, "repeat": repeat,
                             "cap": cap, "episodes": n, "won": won, "fire": fire,
                             "monster": monster, "other": other, "time_limit": limit,
                             "mean_length": f"{length:.1f}"})
                print(f"{os.path.basename(checkpoint)} {name} repeat {repeat} cap {cap}: "
                      f"won {won / n:.3f} fire {fire / n:.3f} monster {monster / n:.3f} "
                      f"time {limit / n:.3f}", flush=True)
    with open(sys.argv[1], "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
