#!/usr/bin/env python3
"""Summarises the A3C schedule comparison of scripts/a3c_schedules.sh.

Reads <runs>/<schedule>_seed<k>.jsonl (the training logs of `shoal a3c train`) and .txt (its
final evaluation line), prints a Markdown table (steps and seconds to the 80% running success
of the last 100 training episodes, per seed, medians, and the median ratios fast / reference) and
writes an SVG with two panels, success vs agent steps and success vs seconds, one line per run.
Only the standard library, so it runs wherever the engine builds.
"""
import glob
import json
import os
import re
import statistics
import sys

COLOURS = {"reference": "#1f77b4", "fast": "#d62728", "sync": "#2ca02c"}


def load_run(path):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    hit = next((r for r in rows if r.get("converged_at", -1) >= 0), None)
    txt = path[: -len(".jsonl")] + ".txt"
    evaluation = None
    if os.path.exists(txt):
        m = re.search(r"episodes won \(([0-9.]+)\)", open(txt).read())
        evaluation = float(m.group(1)) if m else None
    return {
        "rows": rows,
        "steps_to_80": hit["converged_at"] if hit else None,
        "seconds_to_80": hit["elapsed_s"] if hit else None,
        "final_success": rows[-1]["success_rate"] if rows else None,
        "steps_per_s": rows[-1]["steps"] / rows[-1]["elapsed_s"] if rows else None,
        "updates": rows[-1].get("updates") if rows else None,
        "eval": evaluation,
    }


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt(x, digits=0):
    if x is None:
        return "—"
    return f"{x:,.{digits}f}"


def svg(runs, path):
    w, h, pad = 900, 340, 50
    panels = [("steps", "agent steps"), ("elapsed_s", "seconds")]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           'font-family="sans-serif" font-size="12">', '<rect width="100%" height="100%" fill="white"/>']
    pw = (w - 3 * pad) / 2
    for p, (key, label) in enumerate(panels):
        x0, y0 = pad + p * (pw + pad), pad / 2
        ph = h - 2 * pad
        xmax = max(r[key] for run in runs.values() for r in run["rows"]) or 1
        out.append(f'<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        for frac in (0, 0.2, 0.4, 0.6, 0.8, 1.0):
            y = y0 + ph * (1 - frac)
            out.append(f'<text x="{x0 - 6}" y="{y + 4}" text-anchor="end">{frac:.1f}</text>')
            dash = ' stroke-dasharray="4 3"' if frac == 0.8 else ""
            out.append(f'<line x1="{x0}" x2="{x0 + pw}" y1="{y}" y2="{y}" stroke="#ccc"{dash}/>')
        for k in range(5):
            v = xmax * k / 4
            out.append(f'<text x="{x0 + pw * k / 4}" y="{y0 + ph + 16}" text-anchor="middle">'
                       f'{v:,.0f}</text>')
        out.append(f'<text x="{x0 + pw / 2}" y="{y0 + ph + 34}" text-anchor="middle">{label}</text>')
        for name, run in sorted(runs.items()):
            colour = COLOURS.get(name.split("_seed")[0], "black")
            pts = " ".join(f'{x0 + pw * r[key] / xmax:.1f},{y0 + ph * (1 - r["success_rate"]):.1f}'
                           for r in run["rows"])
            out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" '
                       'stroke-width="1.2" opacity="0.8"/>')
    for i, (name, colour) in enumerate(COLOURS.items()):
        out.append(f'<text x="{pad + 10}" y="{pad + 10 + 16 * i}" fill="{colour}">{name}</text>')
    out.append(f'<text x="{pad - 40}" y="{pad / 2 - 6}">success (last 100 episodes)</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    runs_dir = sys.argv[1] if len(sys.argv) > 1 else "docs/results/a3c_schedules/runs"
    runs = {os.path.basename(p)[: -len(".jsonl")]: load_run(p)
            for p in sorted(glob.glob(os.path.join(runs_dir, "*_seed*.jsonl")))}
    schedules = sorted({n.split("_seed")[0] for n in runs}, reverse=True)
    print("| schedule | seed | steps to 80% | seconds to 80% | agent-steps/s | updates | "
          "success at end | evaluation |")
    print("|---|---|---|---|---|---|---|---|")
    med = {}
    for s in schedules:
        mine = {n: r for n, r in runs.items() if n.startswith(s + "_seed")}
        for n, r in sorted(mine.items(), key=lambda kv: int(kv[0].split("_seed")[1])):
            print(f"| {s} | {n.split('_seed')[1]} | {fmt(r['steps_to_80'])} | "
                  f"{fmt(r['seconds_to_80'], 1)} | {fmt(r['steps_per_s'])} | {fmt(r['updates'])} | "
                  f"{fmt(r['final_success'], 2)} | {fmt(r['eval'], 2)} |")
        med[s] = {k: median([r[k] for r in mine.values()])
                  for k in ("steps_to_80", "seconds_to_80", "steps_per_s", "eval")}
        missed = sum(r["steps_to_80"] is None for r in mine.values())
        print(f"| **{s} median** | {len(mine)} runs, {missed} not at 80% | "
              f"{fmt(med[s]['steps_to_80'])} | {fmt(med[s]['seconds_to_80'], 1)} | "
              f"{fmt(med[s]['steps_per_s'])} | | | {fmt(med[s]['eval'], 2)} |")
    if "fast" in med and "reference" in med and med["reference"]["steps_to_80"]:
        f, r = med["fast"], med["reference"]
        if f["steps_to_80"] and f["seconds_to_80"]:
            print(f"\nfast / reference: {f['steps_to_80'] / r['steps_to_80']:.2f}x the agent steps, "
                  f"{r['seconds_to_80'] / f['seconds_to_80']:.2f}x fewer seconds (medians)")
    svg(runs, os.path.join(os.path.dirname(runs_dir.rstrip("/")), "curves.svg"))


if __name__ == "__main__":
    main()
