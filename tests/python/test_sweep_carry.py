"""scripts/sweep_carry.py: runs in progress go to carry/ and back, finished runs never do."""
import importlib.util
from pathlib import Path

_SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "sweep_carry.py"
_spec = importlib.util.spec_from_file_location("sweep_carry", _SCRIPT)
carry = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(carry)


def _run(store, run_id, resume=None, record=False, model=False):
    art = store / "artifacts" / run_id
    art.mkdir(parents=True)
    if resume is not None:
        (art / "resume.ckpt").write_bytes(resume)
        (art / "builds.txt").write_text("3572d39\n")
    if model:
        (art / "model.ckpt").write_bytes(b"model")
    if record:
        (store / "runs").mkdir(exist_ok=True)
        (store / "runs" / f"{run_id}.json").write_text("{}")


def test_save_carries_only_runs_in_progress(tmp_path):
    _run(tmp_path, "a", resume=b"A1")
    _run(tmp_path, "b", resume=b"B1", record=True)  # finished: its resume file is stale
    _run(tmp_path, "c", model=True)  # finished long ago, no resume file
    (tmp_path / "carry" / "old").mkdir(parents=True)  # from an earlier save
    assert carry.main(["x", "save", str(tmp_path)]) == 0
    assert sorted(p.name for p in (tmp_path / "carry").iterdir()) == ["a"]
    assert (tmp_path / "carry" / "a" / "resume.ckpt").read_bytes() == b"A1"
    assert (tmp_path / "carry" / "a" / "builds.txt").read_text() == "3572d39\n"
    assert not (tmp_path / "carry" / "a" / "model.ckpt").exists()


def test_restore_fills_a_fresh_machine_and_removes_carry(tmp_path):
    _run(tmp_path, "a", resume=b"A1")
    _run(tmp_path, "d", resume=b"D1")
    assert carry.main(["x", "save", str(tmp_path)]) == 0
    # The next machine: no artifacts/, and d's record landed before the session ended.
    import shutil
    shutil.rmtree(tmp_path / "artifacts")
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "d.json").write_text("{}")
    assert carry.main(["x", "restore", str(tmp_path)]) == 0
    assert (tmp_path / "artifacts" / "a" / "resume.ckpt").read_bytes() == b"A1"
    assert not (tmp_path / "artifacts" / "d").exists()
    assert not (tmp_path / "carry").exists()


def test_restore_keeps_a_resume_file_already_there(tmp_path):
    _run(tmp_path, "a", resume=b"A1")
    assert carry.main(["x", "save", str(tmp_path)]) == 0
    (tmp_path / "artifacts" / "a" / "resume.ckpt").write_bytes(b"A2")  # trained on since
    assert carry.main(["x", "restore", str(tmp_path)]) == 0
    assert (tmp_path / "artifacts" / "a" / "resume.ckpt").read_bytes() == b"A2"


def test_bad_arguments_are_usage_errors(tmp_path, capsys):
    assert carry.main(["x", "push", str(tmp_path)]) == 2
    assert carry.main(["x", "save", str(tmp_path / "missing")]) == 2
    assert "is not a folder" in capsys.readouterr().err
