#!/usr/bin/env python3
"""Which level features the generalization agents' failures share (docs/generalization.md,
"Where the failures are").

Joins the per-level success of `a3c_generalize` runs (STORE/per_level/<run id>.csv: set, repeat,
level, episodes, successes) with the generated levels' features (`shoal levels check --csv`:
floors, ladders, gaps, fire cells, monsters, shortest solution in agent steps) and prints, per
feature value, the number of test levels and each run's success over their episodes, as a
Markdown table. Only the standard library.

    build/shoal levels check --family target --start 0 --count 500 --csv features.csv
    scripts/kong_failure_features.py features.csv RUN.csv [RUN.csv ...]
    SET=test REPEAT=4 scripts/kong_failure_features.py ...      # the defaults
"""
import csv
import os
import sys

FEATURES = [("fire_cells", "fire cells"), ("solution_steps", "shortest solution (agent steps)"),
            ("floors", "floors"), ("ladders", "ladders"), ("monsters", "monsters"),
            ("gaps", "gaps")]


def value_of(key, value):
    """(sort order, label) of a feature value: solution lengths in bins of 10 steps."""
    v = int(value)
    if key != "solution_steps":
        return (v, str(v))
    if v < 10:
        return (0, "< 10")
    if v >= 30:
        return (30, "≥ 30")
    return (v // 10 * 10, f"{v // 10 * 10}–{v // 10 * 10 + 9}")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    want_set, want_repeat = os.environ.get("SET", "test"), os.environ.get("REPEAT", "4")
    with open(sys.argv[1]) as f:
        features = {row["id"]: row for row in csv.DictReader(f)}
    runs = []
    for path in sys.argv[2:]:
        per_level = {}
        with open(path) as f:
            for row in csv.DictReader(f):
                if row["set"] == want_set and row["repeat"] == want_repeat:
                    per_level[row["level"]] = (int(row["episodes"]), int(row["successes"]))
        missing = [lvl for lvl in per_level if lvl not in features]
        if missing:
            sys.exit(f"{path}: level {missing[0]} is not in {sys.argv[1]} (another id range?)")
        if not per_level:
            sys.exit(f"{path}: no rows of set {want_set!r} at repeat {want_repeat}")
        runs.append((os.path.basename(path).split(".")[0], per_level))
    names = " / ".join(name[:6] for name, _ in runs)
    print(f"| feature | value | levels | success ({names}) |")
    print("|---|---|---|---|")
    for key, label in FEATURES:
        values = sorted({value_of(key, features[lvl][key]) for _, pl in runs for lvl in pl})
        for value in values:
            levels = set()
            cells = []
            for _, pl in runs:
                episodes = wins = 0
                for lvl, (e, w) in pl.items():
                    if value_of(key, features[lvl][key]) == value:
                        levels.add(lvl)
                        episodes += e
                        wins += w
                cells.append(f"{wins / episodes:.2f}" if episodes else "–")
            print(f"| {label} | {value[1]} | {len(levels)} | {' / '.join(cells)} |")

if __name__ == "__main__":
    main()
