#!/usr/bin/env python3
"""The thesis table's stored cells so far, as a Markdown table (docs/world_model.md).

Reads the records of a sweep store of sweeps/seed000_thesis*.json (runs/*.json) and sets each
cell's planner success beside the author's: within 0.03, above or below. A cell with several
seeds (the full-budget store) shows each seed, their mean and, where the 1 M store has the cell,
its value. The sweep's own report (success.csv, nmi.csv and their figures) is written when a
`shoal sweep` command finishes; this reads the cells while one is still running.

    scripts/thesis_cells.py                               # docs/results/seed000/sweep (1 M)
    scripts/thesis_cells.py docs/results/seed000/full     # the full budget, two seeds a cell
"""
import glob
import json
import sys

# The author's planner success by training h_max (learners/world_model/report.cpp).
AUTHOR = {"linear": [.534, .508, .794, .866, .974, .946],
          "complex": [.432, .688, .912, .978, .984, .986, .986, .982]}
ONE_M = "docs/results/seed000/sweep"


def verdict(d):
    return "within 0.03" if abs(d) <= 0.03 else ("above" if d > 0 else "below")


def load(store):
    cells = {}
    for path in glob.glob(f"{store}/runs/*.json"):
        r = json.load(open(path))
        m = r["metrics"]
        cells.setdefault((m["game"] != "complex", m["h_max"]), []).append(r)
    for runs in cells.values():
        runs.sort(key=lambda r: r["seed"])
    return dict(sorted(cells.items()))


def one_seed_table(cells):
    print("| game | h_max | success | author | difference | subsequences | train s | "
          "subsequences/s | eval s | NMI steps 0-3 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for runs in cells.values():
        for r in runs:
            m, t = r["metrics"], r["timing"]
            a = AUTHOR[m["game"]][m["h_max"] - 1]
            d = m["success"] - a
            nmi = ", ".join(f"{x:.3f}" for x in m.get("nmi", [])[:4])
            print(f"| {m['game']} | {m['h_max']} | {m['success']:.3f} | {a:.3f} | {d:+.3f} "
                  f"({verdict(d)}) | {m['samples']:,} | {t['train_seconds']:.0f} | "
                  f"{t['samples_per_s']:.0f} | {t['eval_seconds']:.0f} | {nmi} |")


def seeds_table(cells, one_m):
    print("| game | h_max | success per seed | mean | 1 M (one seed) | author | mean - author | "
          "NMI steps 0-3 (mean) | commits |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, runs in cells.items():
        m0 = runs[0]["metrics"]
        a = AUTHOR[m0["game"]][m0["h_max"] - 1]
        s = [r["metrics"]["success"] for r in runs]
        mean = sum(s) / len(s)
        per_seed = " / ".join(f"{x:.3f} (s{r['seed']})" for x, r in zip(s, runs))
        small = one_m.get(key)
        small_txt = f"{small[0]['metrics']['success']:.3f}" if small else "—"
        steps = min(len(r["metrics"].get("nmi", [])) for r in runs)
        nmi = ", ".join(f"{sum(r['metrics']['nmi'][i] for r in runs) / len(runs):.3f}"
                        for i in range(min(4, steps)))
        commits = ", ".join(sorted({r["timing"].get("commit", "?") for r in runs}))
        d = mean - a
        print(f"| {m0['game']} | {m0['h_max']} | {per_seed} | {mean:.3f} | {small_txt} | {a:.3f} "
              f"| {d:+.3f} ({verdict(d)}) | {nmi} | {commits} |")


def main():
    store = sys.argv[1] if len(sys.argv) > 1 else ONE_M
    cells = load(store)
    if any(len(runs) > 1 for runs in cells.values()) or store.rstrip("/").endswith("full"):
        seeds_table(cells, load(ONE_M) if store.rstrip("/") != ONE_M else {})
    else:
        one_seed_table(cells)


if __name__ == "__main__":
    main()
