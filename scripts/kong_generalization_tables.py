#!/usr/bin/env python3
"""Tables and plots of the Monster Kong generalization experiment (docs/generalization.md).

Reads the records of `a3c_generalize` sweep stores (sweeps/kong_generalization*.json) and writes,
per store: a Markdown table of success on the training levels, the test levels, the shipped
target map and the other ten shipped maps per number of training levels n (mean, 95% CI of the
mean by Student's t, per-seed values) at action repeat 4 and 1; results.csv with one row per run
and set; train_test.svg (train and test success against n, log x, with an "unlimited" point);
test_curves.svg (test success against agent steps, one line per run). For stores whose runs
select parameters on a validation range (select_count > 0), a second table puts the selected
parameters beside the final ones, seed by seed; results.csv then has their rows with sets named
"selected:<set>". Only the standard library.

    scripts/kong_generalization_tables.py                  # every store under docs/results/kong_generalization
    scripts/kong_generalization_tables.py STORE [STORE ...]
"""
import csv
import glob
import json
import math
import os
import sys

# Two-sided 95% Student t quantiles by degrees of freedom (1..10); 1.96 beyond.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
       9: 2.262, 10: 2.228}
SETS = ["train", "test", "target", "shipped"]
UNLIMITED = 1 << 20  # where n = 0 (unlimited) sits on the log axis


def mean_ci(xs):
    n = len(xs)
    m = sum(xs) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    return m, T95.get(n - 1, 1.96) * sd / math.sqrt(n)


def n_label(n):
    return "unlimited" if n == 0 else str(n)


def load(store):
    runs = []
    for path in sorted(glob.glob(os.path.join(store, "runs", "*.json"))):
        r = json.load(open(path))
        m = r["metrics"]
        runs.append({"id": os.path.basename(path)[:-5], "seed": r["seed"],
                     "n": m["train_levels"]["count"], "setup": m["setup"], "m": m,
                     "commit": r.get("timing", {}).get("commit", "")})
    return runs


def table(runs):
    lines = []
    setups = sorted({r["setup"] for r in runs})
    for setup in setups:
        rs = [r for r in runs if r["setup"] == setup]
        steps = sorted({r["m"]["steps"] for r in rs})
        lines.append(f"**{setup}**, {', '.join(f'{s / 1e6:g} M' for s in steps)} agent steps per run\n")
        lines.append("| n | runs | repeat | train | test | gap | target map | other shipped maps | test per seed |")
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for n in sorted({r["n"] for r in rs}, key=lambda n: UNLIMITED if n == 0 else n):
            group = sorted([r for r in rs if r["n"] == n], key=lambda r: r["seed"])
            for rep in ("r4", "r1"):
                cells = []
                for s in SETS:
                    m, ci = mean_ci([r["m"]["success"][s][rep] for r in group])
                    cells.append(f"{m:.3f}" + ("" if math.isnan(ci) else f" ± {ci:.3f}"))
                gap = mean_ci([r["m"]["success"]["train"][rep] - r["m"]["success"]["test"][rep]
                               for r in group])[0]
                per_seed = " ".join(f"{r['m']['success']['test'][rep]:.2f}" for r in group)
                lines.append(f"| {n_label(n)} | {len(group)} | {rep[1]} | {cells[0]} | {cells[1]} | "
                             f"{gap:+.3f} | {cells[2]} | {cells[3]} | {per_seed} |")
        lines.append("")
    return "\n".join(lines)


def selection_table(runs):
    """Final against validation-selected parameters, per run (stores with model selection)."""
    rs = sorted([r for r in runs if "selected" in r["m"]], key=lambda r: (r["n"], r["seed"]))
    if not rs:
        return ""
    lines = ["**Model selection on the validation range** (final parameters → selected ones)\n",
             "| n | seed | selected at (M steps) | validation | test r4 | test r1 | target r4 | "
             "target r1 | other shipped r4 |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rs:
        m, sel = r["m"], r["m"]["selected"]
        cell = lambda s, rep: f"{m['success'][s][rep]:.3f} → {sel['success'][s][rep]:.3f}"
        lines.append(f"| {n_label(r['n'])} | {r['seed']} | {sel['steps'] / 1e6:.1f} | "
                     f"{sel['validation']:.3f} | {cell('test', 'r4')} | {cell('test', 'r1')} | "
                     f"{cell('target', 'r4')} | {cell('target', 'r1')} | {cell('shipped', 'r4')} |")
    for key in ("test", "target"):
        f_m, f_ci = mean_ci([r["m"]["success"][key]["r4"] for r in rs])
        s_m, s_ci = mean_ci([r["m"]["selected"]["success"][key]["r4"] for r in rs])
        fmt = lambda m, ci: f"{m:.3f}" + ("" if math.isnan(ci) else f" ± {ci:.3f}")
        lines.append(f"\nMean {key} success at repeat 4 over {len(rs)} runs: final "
                     f"{fmt(f_m, f_ci)}, selected {fmt(s_m, s_ci)}.")
    lines.append("")
    return "\n".join(lines)


def write_csv(runs, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "setup", "n", "seed", "set", "repeat", "success", "steps", "commit"])
        for r in runs:
            for s, by_rep in sorted(r["m"]["success"].items()):
                for rep, v in sorted(by_rep.items()):
                    w.writerow([r["id"], r["setup"], r["n"], r["seed"], s, rep[1], f"{v:.4f}",
                                r["m"]["steps"], r["commit"]])
            sel = r["m"].get("selected")
            for s, by_rep in sorted(sel["success"].items()) if sel else []:
                for rep, v in sorted(by_rep.items()):
                    w.writerow([r["id"], r["setup"], r["n"], r["seed"], "selected:" + s, rep[1],
                                f"{v:.4f}", sel["steps"], r["commit"]])


def svg_frame(width, height, title, xlabel, ylabel):
    return [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'font-family="sans-serif" font-size="12">',
            f'<rect width="{width}" height="{height}" fill="white"/>',
            f'<text x="{width / 2}" y="18" text-anchor="middle" font-size="14">{title}</text>',
            f'<text x="{width / 2}" y="{height - 6}" text-anchor="middle">{xlabel}</text>',
            f'<text x="14" y="{height / 2}" text-anchor="middle" '
            f'transform="rotate(-90 14 {height / 2})">{ylabel}</text>']


def success_grid(x0, x1, Y):
    """Horizontal grid lines and labels of a success axis from 0 to 1."""
    out = []
    for v in (0, 0.2, 0.4, 0.6, 0.8, 1.0):
        out.append(f'<line x1="{x0}" x2="{x1}" y1="{Y(v)}" y2="{Y(v)}" stroke="#ddd"/>')
        out.append(f'<text x="{x0 - 6}" y="{Y(v) + 4}" text-anchor="end">{v:.1f}</text>')
    return out


def plot_train_test(runs, path):
    W, H, L, R, T, B = 560, 360, 60, 150, 30, 50
    pts = sorted({r["n"] for r in runs}, key=lambda n: UNLIMITED if n == 0 else n)
    if not pts:
        return
    xs = [math.log10(UNLIMITED if n == 0 else n) for n in pts]
    x0, x1 = min(xs) - 0.2, max(xs) + 0.2
    X = lambda v: L + (v - x0) / (x1 - x0) * (W - L - R)
    Y = lambda v: T + (1 - v) * (H - T - B)
    out = svg_frame(W, H, "Success against training levels (repeat 4)", "training levels n (log)",
                    "success")
    out += success_grid(L, W - R, Y)
    for n, x in zip(pts, xs):
        out.append(f'<text x="{X(x)}" y="{H - B + 16}" text-anchor="middle">{n_label(n)}</text>')
    colours = {"train": "#1f77b4", "test": "#d62728", "target": "#2ca02c"}
    legend_y = T + 10
    for setup_i, setup in enumerate(sorted({r["setup"] for r in runs})):
        dash = "" if setup_i == 0 else ' stroke-dasharray="5,3"'
        for s, colour in colours.items():
            line = []
            for n, x in zip(pts, xs):
                vals = [r["m"]["success"][s]["r4"] for r in runs if r["n"] == n and r["setup"] == setup]
                if not vals:
                    continue
                m, ci = mean_ci(vals)
                line.append(f"{X(x):.1f},{Y(m):.1f}")
                out.append(f'<circle cx="{X(x):.1f}" cy="{Y(m):.1f}" r="3" fill="{colour}"/>')
                if not math.isnan(ci):
                    out.append(f'<line x1="{X(x):.1f}" x2="{X(x):.1f}" y1="{Y(min(1, m + ci)):.1f}" '
                               f'y2="{Y(max(0, m - ci)):.1f}" stroke="{colour}"/>')
            if line:
                out.append(f'<polyline points="{" ".join(line)}" fill="none" stroke="{colour}"{dash}/>')
                out.append(f'<line x1="{W - R + 10}" x2="{W - R + 30}" y1="{legend_y}" y2="{legend_y}" '
                           f'stroke="{colour}"{dash}/>')
                out.append(f'<text x="{W - R + 34}" y="{legend_y + 4}">{s}, {setup.split(",")[0]}</text>')
                legend_y += 16
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def plot_curves(runs, path):
    W, H, L, R, T, B = 560, 360, 60, 150, 30, 50
    curves = [(r, r["m"]["test_curve"]) for r in runs if r["m"]["test_curve"]["steps"]]
    if not curves:
        return
    smax = max(max(c["steps"]) for _, c in curves)
    X = lambda v: L + v / smax * (W - L - R)
    Y = lambda v: T + (1 - v) * (H - T - B)
    out = svg_frame(W, H, "Test-level success during training (repeat 4)", "agent steps (M)",
                    "test success")
    out += success_grid(L, W - R, Y)
    for k in range(0, 6):
        s = smax * k / 5
        out.append(f'<text x="{X(s):.1f}" y="{H - B + 16}" text-anchor="middle">{s / 1e6:.1f}</text>')
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
    ns = sorted({r["n"] for r, _ in curves}, key=lambda n: UNLIMITED if n == 0 else n)
    for i, n in enumerate(ns):
        colour = palette[i % len(palette)]
        for r, c in curves:
            if r["n"] != n:
                continue
            pts = " ".join(f"{X(s):.1f},{Y(v):.1f}" for s, v in zip(c["steps"], c["success"]))
            out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-opacity="0.7"/>')
        y = T + 10 + 16 * i
        out.append(f'<line x1="{W - R + 10}" x2="{W - R + 30}" y1="{y}" y2="{y}" stroke="{colour}"/>')
        out.append(f'<text x="{W - R + 34}" y="{y + 4}">n = {n_label(n)}</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    stores = sys.argv[1:] or sorted({os.path.dirname(os.path.dirname(p)) for p in glob.glob(
        "docs/results/kong_generalization/**/runs/*.json", recursive=True)})
    for store in stores:
        runs = load(store)
        if not runs:
            continue
        print(f"## {store}: {len(runs)} runs\n")
        print(table(runs))
        print(selection_table(runs))
        write_csv(runs, os.path.join(store, "results.csv"))
        plot_train_test(runs, os.path.join(store, "train_test.svg"))
        plot_curves(runs, os.path.join(store, "test_curves.svg"))


if __name__ == "__main__":
    main()
