#!/usr/bin/env python3
"""The thesis table's stored cells so far, as a Markdown table (docs/world_model.md).

Reads the records of the sweep store of sweeps/seed000_thesis.json (docs/results/seed000/sweep/
runs/*.json) and sets each cell's planner success beside the author's: within 0.03, above or
below. The sweep's own report (success.csv, nmi.csv and their figures) is written when a
`shoal sweep` command finishes; this reads the cells while one is still running.
"""
import glob
import json
import sys

# The author's planner success by training h_max (learners/world_model/report.cpp).
AUTHOR = {"linear": [.534, .508, .794, .866, .974, .946],
          "complex": [.432, .688, .912, .978, .984, .986, .986, .982]}


def main():
    store = sys.argv[1] if len(sys.argv) > 1 else "docs/results/seed000/sweep"
    rows = []
    for path in glob.glob(f"{store}/runs/*.json"):
        r = json.load(open(path))
        rows.append((r["metrics"], r["timing"]))
    rows.sort(key=lambda mt: (mt[0]["game"] != "complex", mt[0]["h_max"]))
    print("| game | h_max | success | author | difference | subsequences | train s | "
          "subsequences/s | eval s | NMI steps 0-3 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for m, t in rows:
        a = AUTHOR[m["game"]][m["h_max"] - 1]
        d = m["success"] - a
        verdict = "within 0.03" if abs(d) <= 0.03 else ("above" if d > 0 else "below")
        nmi = ", ".join(f"{x:.3f}" for x in m.get("nmi", [])[:4])
        print(f"| {m['game']} | {m['h_max']} | {m['success']:.3f} | {a:.3f} | {d:+.3f} ({verdict}) "
              f"| {m['samples']:,} | {t['train_seconds']:.0f} | {t['samples_per_s']:.0f} | "
              f"{t['eval_seconds']:.0f} | {nmi} |")


if __name__ == "__main__":
    main()
