#!/usr/bin/env python3
"""Markdown tables of the seed-scale curriculum experiment beside the curriculum paper's numbers.

Reads the reports that `shoal sweep` writes from the stored records (table1.json of
sweeps/seed003_table1*.json, table2.json of sweeps/seed003_table2*.json) and prints, per store:
Table 1 (expert pre-training on the ladder concept maps) and Table 2 (agent steps to 80% on the
target map) with the paper's values and a verdict per expert arm. Only the standard library.

    scripts/seed003_tables.py                       # docs/results/seed003 and its rerun/
    scripts/seed003_tables.py DIR [DIR ...]         # stores holding table1/ and table2/
    scripts/seed003_tables.py --per-map [DIR ...]   # also each expert's success per concept map
    scripts/seed003_tables.py --per-map --arm +SPR --arm +FM [DIR ...]   # only those experts
    scripts/seed003_tables.py --target-eval [DIR ...]

With two stores or more, a last table compares the first two arm by arm: each median inside the
other's 95% CI, and the same verdict (the rerun check).

--target-eval adds, per fine-tuning run whose final.ckpt is present, the sampled policy's
success on the target at action repeat 4 (the training protocol) beside the recorded one at
repeat 1.
--per-map runs `shoal a3c eval` (SHOAL, default build/release/apps/shoal) on every expert
checkpoint present under table1/artifacts/, 200 episodes per map, at action repeat 4 (training)
and 1 (inference), both with the 500-action cap.

Verdict of an expert arm against the baseline (the paper: every ladder expert converged about
5x faster): "reproduced" when its steps are lower with Mann-Whitney p < 0.05 (censored runs tie
above every converged one, so the rank test is valid with censoring), "reversed" when they are
higher with p < 0.05, otherwise "not reproduced (no significant difference)". An arm or a
baseline with fewer runs than the paper's five gets "too few runs" instead: with n = 2 against 10
the smallest Mann-Whitney p is 0.03, so two lucky seeds would already read as a reproduction.
"""
import json
import os
import re
import subprocess
import sys

# The curriculum paper's Table 2 (steps to 80% on the target map, mean +- std over 5 runs) and
# Table 1 (expert pre-training success on its concept maps).
PAPER_T2 = {"baseline": (4.515e6, 2.51e6), "RPP": (0.896e6, 0.32e6),
            "+SPR": (1.108e6, 0.70e6), "+FM": (1.139e6, 0.75e6)}
PAPER_T1 = {"RPP": "100% after 8 M steps (5 maps)", "+SPR": "100% after 14.4 M (10 maps)",
            "+FM": "90% after 14.4 M (20 maps)"}
ARMS = ["baseline", "RPP", "+SPR", "+FM", "fire RPP"]
PAPER_T2["fire RPP"] = (None, None)  # the paper's fire experts gave no speed-up (no numbers)
PAPER_T1["fire RPP"] = "—"


def m(x):
    if x is None:
        return "—"
    return f"{x / 1e6:.2f} M" if x >= 5e4 else f"{x:,.0f}"


def load(path):
    return json.load(open(path)) if os.path.exists(path) else None


def table1(t1):
    print("| setup | arm | runs | pre-training success: mean (min–max) | converged to 80% "
          "(censored at the budget) | paper |")
    print("|---|---|---|---|---|---|")
    for setup, arms in sorted(t1["setups"].items()):
        for arm in ARMS[1:]:
            if arm not in arms:
                continue
            a = arms[arm]
            s, st = a["pretrain_success"], a["steps_to_threshold"]
            print(f"| {setup} | {arm} | {len(a['runs'])} | {s['mean']:.2f} ({s['min']:.2f}–{s['max']:.2f}) "
                  f"| {st['converged']} ({st['censored']}) | {PAPER_T1[arm]} |")


# The runs per arm the paper reports; a verdict on fewer is withheld.
MIN_RUNS = 5


def verdict(arm, base_n):
    """The verdict of one expert arm (a table2.json arm entry) against a baseline of base_n runs."""
    v = arm.get("vs_baseline")
    if not v:
        return "—"
    if min(arm["n"], base_n) < MIN_RUNS:
        return f"too few runs (n {arm['n']} and {base_n}; {MIN_RUNS} needed)"
    mw = v["mann_whitney"]  # z > 0: the baseline's steps rank above the arm's (the arm is faster)
    if mw["p"] >= 0.05:
        return "not reproduced (no significant difference)"
    return "reproduced (faster)" if mw["z"] > 0 else "reversed (slower)"


def table2(t2):
    print("| setup | arm | n | converged | censored | mean ± std | median [q1, q3] | "
          "95% CI of the median | paper mean ± std | baseline / arm (medians) | Welch p | "
          "Mann–Whitney p | Gehan p | from a failed pre-training | verdict |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for setup, arms in sorted(t2["setups"].items()):
        base = arms.get("baseline")
        for arm in ARMS:
            if arm not in arms:
                continue
            a = arms[arm]
            paper = PAPER_T2[arm]
            ratio = (f"{base['median'] / a['median']:.2f}×" if base and a["median"] else "—")
            v = a.get("vs_baseline")
            base_n = base["n"] if base else 0
            # A test that the report could not make (one run per arm) is absent.
            def p_of(test):
                return f"{v[test]['p']:.2g}" if v and test in v else "—"
            welch, mw, gehan = (p_of(t) for t in ("welch_baseline_minus_arm", "mann_whitney",
                                                  "gehan"))
            failed = a.get("from_failed_pretraining", "—")
            lower = " (lower bound)" if a.get("censored_counted_at_cap") else ""
            print(f"| {setup} | {arm} | {a['n']} | {a['converged']} | {a['censored']} | "
                  f"{m(a['mean'])} ± {m(a['std'])}{lower} | {m(a['median'])} [{m(a['q1'])}, "
                  f"{m(a['q3'])}] | [{m(a['median_ci'][0])}, {m(a['median_ci'][1])}] | "
                  f"{m(paper[0])} ± {m(paper[1])} | {ratio if arm != 'baseline' else '—'} | "
                  f"{welch} | {mw} | {gehan} | {failed} | {verdict(a, base_n)} |")


def eval_success(shoal, ckpt, config):
    out = subprocess.run([shoal, "a3c", "eval", ckpt, "--episodes", "200", "--config",
                          json.dumps(config)], capture_output=True, text=True, check=True).stdout
    return float(re.search(r"episodes won \(([0-9.]+)\)", out).group(1))


def per_map(d, t1, only_arms=None):
    shoal = os.environ.get("SHOAL", "build/release/apps/shoal")
    print("| setup | arm | seed | " + " | ".join(
        f"{os.path.basename(m)[:-4]} r4 / r1" for m in next(iter(next(iter(
            t1["setups"].values())).values()))["runs"][0]["maps"]) + " |")
    first = True
    for setup, arms in sorted(t1["setups"].items()):
        for arm in ARMS[1:]:
            if only_arms and arm not in only_arms:
                continue
            for r in arms.get(arm, {}).get("runs", []):
                ckpt = os.path.join(d, "table1", "artifacts", r["id"], "final.ckpt")
                if not os.path.exists(ckpt):
                    continue
                cells = []
                for m in r["maps"]:
                    env = {"env": {"maps": [m]}}
                    cells.append(" / ".join(
                        f"{eval_success(shoal, ckpt, dict(env, eval_action_repeat=rep)):.2f}"
                        for rep in (4, 1)))
                if first:
                    print("|---|---|---|" + "---|" * len(cells))
                    first = False
                print(f"| {setup} | {arm} | {r['seed']} | " + " | ".join(cells) + " |")


def target_eval(d, t2):
    shoal = os.environ.get("SHOAL", "build/release/apps/shoal")
    print("| setup | arm | seed | steps to 80% | success at repeat 1 (recorded) | at repeat 4 |")
    print("|---|---|---|---|---|---|")
    for setup, arms in sorted(t2["setups"].items()):
        for arm in ARMS:
            for r in arms.get(arm, {}).get("runs", []):
                ckpt = os.path.join(d, "table2", "artifacts", r["id"], "final.ckpt")
                if not os.path.exists(ckpt):
                    continue
                s = r["steps_to_threshold"]
                steps = m(s) if isinstance(s, (int, float)) else f"censored at {m(s['censored_at'])}"
                r4 = eval_success(shoal, ckpt, {"eval_action_repeat": 4})
                print(f"| {setup} | {arm} | {r['seed']} | {steps} | {r['eval_success']:.3f} | "
                      f"{r4:.3f} |")


def agreement(stores):
    """Whether the conclusion survives a rerun: per setup and arm present in the first two
    stores, each store's median against the other's 95% CI, and the two verdicts."""
    (da, a), (db, b) = stores[:2]
    print(f"Rerun agreement ({da} against {db}):\n")
    print("| setup | arm | median [95% CI], first | median [95% CI], rerun | each median inside "
          "the other's CI | verdict, first | verdict, rerun | same verdict |")
    print("|---|---|---|---|---|---|---|---|")
    for setup in sorted(set(a["setups"]) & set(b["setups"])):
        for arm in ARMS:
            x, y = a["setups"][setup].get(arm), b["setups"][setup].get(arm)
            if not x or not y or x["median"] is None or y["median"] is None:
                continue
            inside = (y["median_ci"][0] <= x["median"] <= y["median_ci"][1] and
                      x["median_ci"][0] <= y["median"] <= x["median_ci"][1])
            bx, by = (s["setups"][setup].get("baseline", {}).get("n", 0) for s in (a, b))
            vx, vy = verdict(x, bx), verdict(y, by)
            print(f"| {setup} | {arm} | {m(x['median'])} [{m(x['median_ci'][0])}, "
                  f"{m(x['median_ci'][1])}] (n {x['n']}) | {m(y['median'])} "
                  f"[{m(y['median_ci'][0])}, {m(y['median_ci'][1])}] (n {y['n']}) | "
                  f"{'yes' if inside else 'no'} | {vx} | {vy} | "
                  f"{'yes' if vx == vy else 'no'} |")


def main():
    args = sys.argv[1:]
    maps = "--per-map" in args
    evals = "--target-eval" in args
    only_arms = [args[i + 1] for i, a in enumerate(args[:-1]) if a == "--arm"]
    args = [a for i, a in enumerate(args)
            if a not in ("--per-map", "--target-eval", "--arm") and (i == 0 or args[i - 1] != "--arm")]
    dirs = args or ["docs/results/seed003", "docs/results/seed003/rerun"]
    table2s = []
    for d in dirs:
        # A sweep pair's stores: table1/ and table2/ (the seed-scale configs) or pretrain/ and
        # finetune/ (shoal a3c curriculum, the tiny-map experiment).
        t1 = load(os.path.join(d, "table1", "table1.json")) or load(
            os.path.join(d, "pretrain", "table1.json"))
        t2 = load(os.path.join(d, "table2", "table2.json")) or load(
            os.path.join(d, "finetune", "table2.json"))
        if not t1 and not t2:
            continue
        print(f"\n#### {d}\n")
        if t1:
            table1(t1)
            print()
            if maps:
                per_map(d, t1, only_arms)
                print()
        if t2:
            table2s.append((d, t2))
            table2(t2)
            if evals:
                print()
                target_eval(d, t2)

    if len(table2s) >= 2:
        print()
        agreement(table2s)


if __name__ == "__main__":
    main()
