"""The verdicts that scripts/seed003_tables.py prints for the curriculum paper's Table 2."""
import importlib.util
from pathlib import Path

_SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "seed003_tables.py"
_spec = importlib.util.spec_from_file_location("seed003_tables", _SCRIPT)
tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tables)


def _arm(n, p, z):
    return {"n": n, "vs_baseline": {"mann_whitney": {"p": p, "z": z}}}


def test_verdict_follows_the_rank_test_at_full_size():
    assert tables.verdict(_arm(10, 1e-5, 3.0), 10) == "reproduced (faster)"
    assert tables.verdict(_arm(10, 1e-3, -3.0), 10) == "reversed (slower)"
    assert tables.verdict(_arm(5, 0.2, 1.0), 5) == "not reproduced (no significant difference)"


def test_verdict_is_withheld_below_the_papers_five_runs():
    # Two seeds against ten already reach p = 0.03: without the floor this reads "reproduced".
    assert tables.verdict(_arm(2, 0.03, 2.2), 10) == "too few runs (n 2 and 10; 5 needed)"
    assert tables.verdict(_arm(10, 1e-5, 3.0), 4).startswith("too few runs (n 10 and 4;")


def test_baseline_row_has_no_verdict():
    assert tables.verdict({"n": 10}, 10) == "—"


def test_table2_prints_the_withheld_verdict(capsys):
    summary = {"converged": 2, "censored": 0, "mean": 1.3e6, "std": 1e5, "median": 1.3e6,
               "q1": 1.25e6, "q3": 1.33e6, "median_ci": [1.2e6, 1.4e6]}
    base = dict(summary, n=10, converged=10, median=2e6)
    fm = dict(summary, n=2, vs_baseline={"mann_whitney": {"p": 0.03, "z": 2.2}})
    tables.table2({"setups": {"conv,reference": {"baseline": base, "+FM": fm}}})
    row = [r for r in capsys.readouterr().out.splitlines() if "| +FM |" in r][0]
    assert row.endswith("| too few runs (n 2 and 10; 5 needed) |")
    assert "| 1.54× |" in row
