#!/usr/bin/env python3
"""The CI perf-regression gate (docs/perf_gate.md). Python 3 standard library only.

Primary, enforced: instruction counts (callgrind "Ir") of fixed-work drivers, one per env kernel,
compared with the committed baseline; a case fails when it executes more than (1 + tolerance)
times its baseline instructions. Callgrind counts do not depend on the machine's load, so the
gate passes on a noisy shared machine and fails on real extra work.

Secondary, informational only: Google Benchmark medians of the env-step benchmarks divided by a
yardstick benchmark measured in the same run, next to the baseline's ratios.

A case also fails when its result hash differs from the baseline's (the kernel now computes
something else: a faster kernel that computes something else is not faster) and every case fails
when the driver was built with another toolchain than the baseline's (its counts are not
comparable). Both say how to refresh the baseline, which is then committed with the change.

Exit status: 0 pass, 1 regression (instructions, result hash or build), 2 the gate could not run.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import unittest

# Used when a baseline is first written; afterwards the baseline's own case list is the source.
DEFAULT_CASES = [
    {"name": "fish_maze", "env": "FishMaze-v0", "config": {}, "num_envs": 4096, "steps": 20},
    {"name": "mnist_pixels", "env": "MnistGame-v0", "config": {"obs": "pixels"},
     "num_envs": 2048, "steps": 20},
    {"name": "mnist_index", "env": "MnistGame-v0", "config": {"obs": "index"},
     "num_envs": 4096, "steps": 20},
    {"name": "kong_grid", "env": "MonsterKong-v0", "config": {"obs": "grid", "action_repeat": 1},
     "num_envs": 4096, "steps": 20},
    {"name": "kong_pixels", "env": "MonsterKong-v0", "config": {"obs": "pixels"},
     "num_envs": 1024, "steps": 20},
    # The learners' hot paths (bench/gate_learner_count.cpp): "size" is the case's batch, a unit
    # one update (td_modayil), latent step (wm_rollout), plan (wm_plan) or trained agent step.
    {"name": "td_modayil", "learner": "td_modayil", "size": 2160, "steps": 2},
    {"name": "wm_rollout", "learner": "wm_rollout", "size": 256, "steps": 4},
    {"name": "wm_plan", "learner": "wm_plan", "size": 1, "steps": 4},
    {"name": "a3c_mlp", "learner": "a3c_mlp", "size": 8, "steps": 1},
    {"name": "a3c_conv", "learner": "a3c_conv", "size": 2, "steps": 1},
    # The Python step path (bench/gate_python_step.py): Ir of `steps` vector-env steps.
    {"name": "python_step", "python": "FishMaze-v0", "num_envs": 256, "steps": 200},
]
CASE_KEYS = ("name", "env", "learner", "python", "config", "num_envs", "size", "steps")
# The Python case runs the script with this many steps and with this many plus the case's; the
# difference of the two counts is the case's (start-up and imports cancel).
PYTHON_BASE_STEPS = 10
# Two unmodified runs agree to 0.2 % or better (docs/perf_gate.md), so 3 % is 15 times the
# spread: a real 4 % regression fails, noise never does.
DEFAULT_TOLERANCE = 0.03
# Two runs of the same build must agree this closely (callgrind is deterministic up to a few
# allocator and libc start-up effects outside the measured region).
REPEAT_TOLERANCE = 0.002
YARDSTICK = "BM_PhiloxDraw"
TIMING_FILTER = "^(BM_PhiloxDraw|BM_Step/.*/16384/1)$"


class GateError(Exception):
    """The gate could not measure (missing tool, driver failure): exit status 2."""


# ----------------------------------------------------------------------------------------------
# Measuring

def parse_callgrind_total(text):
    """Total Ir of a callgrind output file ("totals:" or, in older files, "summary:")."""
    for key in ("totals:", "summary:"):
        m = re.search(r"^" + key + r"\s+(\d+)", text, re.MULTILINE)
        if m:
            return int(m.group(1))
    raise GateError("no totals/summary line in the callgrind output")


def driver_info(driver):
    out = subprocess.run([driver, "--info"], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise GateError(f"{driver} --info failed: {out.stderr.strip()}")
    info = json.loads(out.stdout)
    if not info.pop("callgrind_requests", False):
        raise GateError(f"{driver} was built without <valgrind/callgrind.h>: it cannot mark the "
                        "measured region (install valgrind, then rebuild the gate preset)")
    vg = subprocess.run(["valgrind", "--version"], capture_output=True, text=True, check=False)
    info["valgrind"] = vg.stdout.strip()
    return info


def callgrind(name, cmd, env, instr_atstart):
    """Runs cmd under callgrind, one output file per thread. Returns the driver's JSON report
    and the Ir of each thread, in thread order."""
    with tempfile.TemporaryDirectory(prefix="shoal_gate_") as tmp:
        out_file = os.path.join(tmp, "callgrind.out")
        vg = ["valgrind", "--tool=callgrind", f"--instr-atstart={instr_atstart}",
              "--separate-threads=yes", f"--callgrind-out-file={out_file}"]
        try:
            proc = subprocess.run(vg + cmd, capture_output=True, text=True, env=env, check=False)
        except FileNotFoundError as e:
            raise GateError("valgrind is not installed (scripts/install_deps.sh installs it)") from e
        if proc.returncode != 0:
            raise GateError(f"case {name}: driver failed ({proc.returncode}):\n"
                            + proc.stderr[-2000:])
        # Thread files are callgrind.out-01, -02, ... (thread 1 is the main thread).
        files = sorted(f for f in os.listdir(tmp) if re.fullmatch(r"callgrind\.out-\d+", f))
        per_thread = []
        for name_ in files:
            with open(os.path.join(tmp, name_), encoding="utf-8") as f:
                per_thread.append(parse_callgrind_total(f.read()))
    if not per_thread:
        raise GateError(f"case {name}: callgrind wrote no output")
    return json.loads(proc.stdout.strip().splitlines()[-1]), per_thread


def case_command(case, drivers):
    """The driver command line of an env or learner case."""
    if "learner" in case:
        if not drivers.get("learner"):
            raise GateError(f"case {case['name']}: needs --learner-driver (gate_learner_count)")
        return [drivers["learner"], case["learner"], str(case["size"]), str(case["steps"])]
    return [drivers["env"], case["env"], json.dumps(case["config"]), str(case["num_envs"]),
            str(case["steps"])]


def run_python_case(case, drivers, env):
    """Ir of `steps` Python vector-env steps: two runs of bench/gate_python_step.py, with
    PYTHON_BASE_STEPS steps and with that plus the case's; the difference is the count."""
    if not drivers.get("python_dir"):
        raise GateError(f"case {case['name']}: needs --python-dir (the gate build's python/)")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench",
                          "gate_python_step.py")
    env = dict(env, PYTHONPATH=drivers["python_dir"], PYTHONHASHSEED="0")
    totals, report = [], None
    for steps in (PYTHON_BASE_STEPS, PYTHON_BASE_STEPS + case["steps"]):
        cmd = [drivers["python"], script, case["python"], str(case["num_envs"]), str(steps)]
        report, per_thread = callgrind(case["name"], cmd, env, "yes")
        totals.append(sum(per_thread))
    return totals[1] - totals[0], report


def run_case(drivers, case):
    """Ir of one case's measured region, plus the driver's report (hash, extra steps)."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    inject = os.environ.get("SHOAL_GATE_INJECT_SLOWDOWN")
    if "python" in case:
        if inject:
            raise GateError("SHOAL_GATE_INJECT_SLOWDOWN has no effect on the python case")
        ir, report = run_python_case(case, drivers, env)
    else:
        report, per_thread = callgrind(case["name"], case_command(case, drivers), env, "no")
        # A case whose work runs in threads it starts (the A3C worker) counts those only: its
        # calling thread waits in a loop whose length depends on wall time.
        ir = sum(per_thread[1:]) if report.get("threads") == "workers" else sum(per_thread)
    if ir <= 0:
        raise GateError(f"case {case['name']}: callgrind counted nothing in the measured region")
    return ir, report


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            m = re.search(r"^model name\s*:\s*(.+)$", f.read(), re.MULTILINE)
        return f"{m.group(1).strip()}, {os.cpu_count()} CPUs" if m else "unknown"
    except OSError:
        return "unknown"


def run_timing(bench, repetitions):
    """Medians of the env-step benchmarks as ratios to the yardstick, all from one run."""
    cmd = [bench, f"--benchmark_filter={TIMING_FILTER}", f"--benchmark_repetitions={repetitions}",
           "--benchmark_min_time=0.05", "--benchmark_format=json"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise GateError(f"{bench} failed: {proc.stderr[-1000:]}")
    runs = {}
    for b in json.loads(proc.stdout)["benchmarks"]:
        if b.get("run_type") == "iteration" and "items_per_second" in b:
            runs.setdefault(b["run_name"], []).append(b["items_per_second"])
    if YARDSTICK not in runs:
        raise GateError(f"the yardstick {YARDSTICK} did not run")
    yard = statistics.median(runs[YARDSTICK])
    return {name: statistics.median(v) / yard for name, v in runs.items() if name != YARDSTICK}


# ----------------------------------------------------------------------------------------------
# Comparing (pure functions, covered by --self-test)

def build_mismatch(baseline_build, info):
    """Descriptions of how this build differs from the baseline's (empty when it matches)."""
    diffs = []
    for key in ("compiler", "flags", "valgrind"):
        if baseline_build.get(key) != info.get(key):
            diffs.append(f"{key}: baseline '{baseline_build.get(key)}', this build '{info.get(key)}'")
    return diffs


def compare(baseline_cases, measured, tolerance):
    """Per-case verdicts: list of (name, base_ir, ir, ratio, verdict)."""
    rows = []
    for case in baseline_cases:
        name = case["name"]
        if name not in measured:
            continue
        ratio = measured[name] / case["ir"]
        if ratio > 1 + tolerance:
            verdict = "REGRESSION"
        elif ratio < 1 - tolerance:
            verdict = "faster (consider --update-baseline)"
        else:
            verdict = "ok"
        rows.append((name, case["ir"], measured[name], ratio, verdict))
    return rows


def decide(rows, mismatch, hash_changes):
    """Exit status from the verdicts: 1 on a regression, on a build that differs from the
    baseline's (counts not comparable) or on a changed result hash; else 0."""
    regressed = any(r[4] == "REGRESSION" for r in rows)
    return 1 if (regressed or mismatch or hash_changes) else 0


def hash_changes(cases, reports):
    """Names of the cases whose result hash differs from the baseline's."""
    return [c["name"] for c in cases if reports[c["name"]]["hash"] != c.get("hash")]


REFRESH = ("If the change is intended, run scripts/perf_gate.sh --update-baseline and commit "
           "bench/baseline/perf_gate.json in the same commit.")


# ----------------------------------------------------------------------------------------------
# Reporting

def work_units(case):
    """Agent steps of an env or Python case; a learner case's units (see DEFAULT_CASES)."""
    if "learner" in case:
        return case["units"]
    return case["num_envs"] * case["steps"]


def per_agent_step(ir, case):
    return ir / work_units(case)


def print_table(rows, cases_by_name, tolerance):
    print(f"{'case':<14} {'baseline Ir/unit':>17} {'Ir/unit':>10} {'ratio':>7}  verdict "
          f"(fail above {1 + tolerance:.2f})")
    for name, base, ir, ratio, verdict in rows:
        c = cases_by_name[name]
        print(f"{name:<14} {per_agent_step(base, c):>17.1f} {per_agent_step(ir, c):>10.1f} "
              f"{ratio:>7.4f}  {verdict}")


def loud(lines):
    bar = "!" * 78
    print(bar)
    for line in lines:
        print("!! " + line)
    print(bar)


def print_timing(ratios, base_ratios):
    print(f"\ntiming (informational, not enforced): median items/s relative to {YARDSTICK} "
          "in the same run")
    for name in sorted(ratios):
        base = base_ratios.get(name)
        rel = f"{ratios[name] / base:6.2f}x baseline" if base else "(no baseline)"
        print(f"  {name:<60} {ratios[name]:9.5f}  {rel}")


# ----------------------------------------------------------------------------------------------

def measure_all(drivers, cases):
    measured, reports = {}, {}
    for case in cases:
        measured[case["name"]], reports[case["name"]] = run_case(drivers, case)
    return measured, reports


def drivers_of(args):
    return {"env": args.driver, "learner": args.learner_driver, "python_dir": args.python_dir,
            "python": args.python}


def baseline_cases(old, only):
    """The case definitions to measure: the baseline's own, then DEFAULT_CASES' new ones; with
    `only`, just those names (a partial refresh, e.g. for cases added since)."""
    known = {c["name"]: c for c in DEFAULT_CASES}
    known.update({c["name"]: c for c in (old.get("cases", []) if old else [])})
    names = [c["name"] for c in (old.get("cases", []) if old else [])]
    names += [c["name"] for c in DEFAULT_CASES if c["name"] not in names]
    if only:
        unknown = sorted(set(only) - set(names))
        if unknown:
            raise GateError(f"--case {', '.join(unknown)}: no such case (known: {', '.join(names)})")
        names = [n for n in names if n in only]
    return [{k: known[n][k] for k in CASE_KEYS if k in known[n]} for n in names]


def update_baseline(args, old):
    if os.environ.get("SHOAL_GATE_INJECT_SLOWDOWN"):
        raise GateError("refusing to write a baseline with SHOAL_GATE_INJECT_SLOWDOWN set")
    info = driver_info(args.driver)
    if args.case and old and build_mismatch(old["build"], info):
        raise GateError("--case refreshes part of a baseline, whose other cases come from another "
                        "build; run --update-baseline without --case")
    cases = baseline_cases(old, args.case)
    measured, reports = measure_all(drivers_of(args), cases)
    for c in cases:
        c["ir"] = measured[c["name"]]
        if "learner" in c:
            c["units"] = reports[c["name"]]["units"]
        c["ir_per_agent_step"] = round(per_agent_step(c["ir"], c), 2)
        c["hash"] = reports[c["name"]]["hash"]
    # A partial refresh keeps every other case of the baseline as it was, in its place.
    fresh = {c["name"]: c for c in cases}
    merged = [fresh.pop(c["name"], c) for c in (old.get("cases", []) if old else [])]
    merged += [c for c in cases if c["name"] in fresh]
    new = {
        "about": "Perf gate baseline (docs/perf_gate.md); rewrite with scripts/perf_gate.sh "
                 "--update-baseline",
        "tolerance": old.get("tolerance", DEFAULT_TOLERANCE) if old else DEFAULT_TOLERANCE,
        "build": info,
        "cases": merged,
    }
    if args.bench and not args.case:
        new["timing"] = {"yardstick": YARDSTICK, "machine": cpu_model(),
                         "ratios": run_timing(args.bench, args.repetitions)}
    elif old and "timing" in old:
        new["timing"] = old["timing"]
    with open(args.baseline, "w", encoding="utf-8") as f:
        json.dump(new, f, indent=2, sort_keys=False)
        f.write("\n")
    print(f"wrote {args.baseline}")
    print_table([(c["name"], c["ir"], c["ir"], 1.0, "new") for c in cases],
                {c["name"]: c for c in cases}, new["tolerance"])
    return 0


def gate(args):
    with open(args.baseline, encoding="utf-8") as f:
        baseline = json.load(f)
    tolerance = args.tolerance if args.tolerance is not None else baseline["tolerance"]
    cases = [c for c in baseline["cases"] if not args.case or c["name"] in args.case]
    if not cases:
        raise GateError(f"no baseline case named {args.case}")
    info = driver_info(args.driver)
    mismatch = build_mismatch(baseline["build"], info)
    if mismatch:
        loud(["FAIL: the baseline was recorded with a different build; instruction counts",
              "depend on the compiler and flags, so these counts cannot be compared with it.",
              *mismatch,
              "Run scripts/perf_gate.sh --update-baseline with this toolchain on the parent",
              "commit, commit the baseline, then rerun the gate on the change."])
    inject = os.environ.get("SHOAL_GATE_INJECT_SLOWDOWN")
    if inject:
        print(f"note: SHOAL_GATE_INJECT_SLOWDOWN={inject} (artificial slow-down injected)")

    measured, reports = measure_all(drivers_of(args), cases)
    rows = compare(cases, measured, tolerance)
    by_name = {c["name"]: c for c in cases}
    print_table(rows, by_name, tolerance)
    changed = hash_changes(cases, reports)
    for name in changed:
        print(f"FAIL: {name}: result hash {reports[name]['hash']} differs from the baseline's "
              f"{by_name[name].get('hash')}: the kernel computes something else now. {REFRESH}")
    status = decide(rows, mismatch, changed)

    if args.repeat_check:
        again, _ = measure_all(drivers_of(args), cases)
        print("repeat run:")
        rows2 = compare(cases, again, tolerance)
        print_table(rows2, by_name, tolerance)
        for name in measured:
            drift = abs(again[name] - measured[name]) / measured[name]
            print(f"  {name}: run-to-run difference {drift:.2e} (allowed {REPEAT_TOLERANCE})")
            if drift > REPEAT_TOLERANCE:
                print(f"FAIL: {name} is not reproducible between two runs")
                status = max(status, 1)
        status = max(status, decide(rows2, mismatch, changed))

    if args.bench and not args.no_timing:
        try:
            print_timing(run_timing(args.bench, args.repetitions),
                         baseline.get("timing", {}).get("ratios", {}))
        except GateError as e:
            print(f"timing skipped: {e}")

    if status != 0:
        why = [w for w, bad in (("instruction counts regressed",
                                 any(r[4] == "REGRESSION" for r in rows)),
                                ("the build differs from the baseline's", mismatch),
                                ("result hashes changed", changed)) if bad]
        print("perf gate: FAIL: " + "; ".join(why) + ". " + REFRESH)
    else:
        print("perf gate: PASS")
    if args.expect_fail:
        print("(--expect-fail: " + ("the gate caught the slow-down, as it must)" if status == 1
                                   else "the gate did NOT catch the slow-down)"))
        return 0 if status == 1 else 1
    return status


# ----------------------------------------------------------------------------------------------
# Self-test of the comparator on synthetic figures.

class ComparatorTest(unittest.TestCase):
    CASES = [{"name": "a", "ir": 1000, "num_envs": 10, "steps": 10, "hash": "h1"}]

    def verdict(self, ir, tol=DEFAULT_TOLERANCE):
        return compare(self.CASES, {"a": ir}, tol)[0][4]

    def test_within_tolerance_passes(self):
        self.assertEqual(self.verdict(1000), "ok")
        self.assertEqual(self.verdict(1029), "ok")
        self.assertEqual(decide(compare(self.CASES, {"a": 1029}, 0.03), [], []), 0)

    def test_above_tolerance_fails(self):
        self.assertEqual(self.verdict(1031), "REGRESSION")
        self.assertEqual(decide(compare(self.CASES, {"a": 1040}, 0.03), [], []), 1)

    def test_faster_passes_with_a_note(self):
        self.assertTrue(self.verdict(500).startswith("faster"))
        self.assertEqual(decide(compare(self.CASES, {"a": 500}, 0.03), [], []), 0)

    def test_build_mismatch_fails(self):
        base = {"compiler": "GNU 12.2.0", "flags": "x", "valgrind": "valgrind-3.19.0"}
        info = dict(base, compiler="GNU 13.1.0")
        mismatch = build_mismatch(base, info)
        self.assertEqual(len(mismatch), 1)
        self.assertIn("GNU 13.1.0", mismatch[0])
        rows = compare(self.CASES, {"a": 1000}, 0.03)
        self.assertEqual(decide(rows, mismatch, []), 1)
        self.assertEqual(build_mismatch(base, dict(base)), [])

    def test_changed_result_hash_fails(self):
        rows = compare(self.CASES, {"a": 900}, 0.03)
        self.assertEqual(hash_changes(self.CASES, {"a": {"hash": "h1"}}), [])
        changed = hash_changes(self.CASES, {"a": {"hash": "h2"}})
        self.assertEqual(changed, ["a"])
        self.assertEqual(decide(rows, [], changed), 1)

    def test_parse_callgrind_totals(self):
        text = "version: 1\ncmd: x\nevents: Ir\nfl=a.cpp\nfn=f\n3 100\nsummary: 4242\ntotals: 4242\n"
        self.assertEqual(parse_callgrind_total(text), 4242)
        with self.assertRaises(GateError):
            parse_callgrind_total("events: Ir\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--driver", help="the gate preset's gate_step_count")
    p.add_argument("--learner-driver", help="the gate preset's gate_learner_count")
    p.add_argument("--python-dir", help="the gate build's python/ (PYTHONPATH of the Python case)")
    # python/CMakeLists.txt builds the module for the system interpreter.
    p.add_argument("--python", default="/usr/bin/python3" if os.path.exists("/usr/bin/python3")
                   else sys.executable, help="the interpreter the gate's Python module is built for")
    p.add_argument("--baseline", help="bench/baseline/perf_gate.json")
    p.add_argument("--bench", help="shoal_micro_bench for the informational timing part")
    p.add_argument("--repetitions", type=int, default=5, help="timing repetitions (median)")
    p.add_argument("--case", action="append", help="run only this case (repeatable)")
    p.add_argument("--tolerance", type=float, help="relative tolerance (default: baseline's)")
    p.add_argument("--no-timing", action="store_true", help="skip the timing part")
    p.add_argument("--update-baseline", action="store_true",
                   help="rewrite the baseline (with --case: only those cases, the rest kept)")
    p.add_argument("--repeat-check", action="store_true",
                   help="measure twice; both must pass and agree")
    p.add_argument("--expect-fail", action="store_true",
                   help="succeed only if the gate reports a regression (its own test)")
    p.add_argument("--self-test", action="store_true", help="test the comparator and exit")
    args = p.parse_args()
    if args.self_test:
        suite = unittest.defaultTestLoader.loadTestsFromTestCase(ComparatorTest)
        return 0 if unittest.TextTestRunner(verbosity=2).run(suite).wasSuccessful() else 1
    if not args.driver or not args.baseline:
        p.error("--driver and --baseline are required")
    try:
        if args.update_baseline:
            old = None
            if os.path.exists(args.baseline):
                with open(args.baseline, encoding="utf-8") as f:
                    old = json.load(f)
            return update_baseline(args, old)
        return gate(args)
    except GateError as e:
        print(f"perf gate: ERROR: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
