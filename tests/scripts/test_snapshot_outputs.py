"""scripts/snapshot_outputs.py compares two runs' outputs with what changes from run to run
masked, and nothing else: two folders that differ only in times, the code's version and
the lock file compare equal; a changed number does not."""

from __future__ import annotations

import json
from pathlib import Path

from helpers import load_script

script = load_script("snapshot_outputs")


def _run(root: Path, version: str, seconds: float, mean: float) -> Path:
    """A results folder as a reproduction leaves it, reduced to what the masking meets."""
    store = root / "runs" / f"episodes20-seed0-{version}"
    store.mkdir(parents=True)
    (store / "episodes.csv").write_text(f"team,total_time,solve_seconds\nnone,{mean},{seconds}\n")
    (root / "reproduction.json").write_text(
        json.dumps({"results_version": version, "seconds": seconds, "episodes": 20})
    )
    (root / "report.md").write_text(f"wall time {seconds} s\n\nNone total {mean}\n")
    (root / ".reproduce.lock").write_text(str(seconds))
    return root


def test_times_versions_and_the_lock_are_masked(tmp_path: Path, capsys) -> None:
    before = _run(tmp_path / "a", "0123456789ab", 1.5, 25.2)
    after = _run(tmp_path / "b", "ba9876543210", 7.25, 25.2)
    assert script.compare(before, after) == 0
    assert "0 differ" in capsys.readouterr().out


def test_a_changed_result_differs(tmp_path: Path, capsys) -> None:
    before = _run(tmp_path / "a", "0123456789ab", 1.5, 25.2)
    after = _run(tmp_path / "b", "0123456789ab", 1.5, 25.3)
    assert script.compare(before, after) == 1
    out = capsys.readouterr().out
    assert "differs: report.md" in out
    assert "differs: runs/episodes20-seed0-<version>/episodes.csv" in out
