"""A short run of scripts/fuzz_cli.py: the project's hostile corpus and seeded mutations
against both readers and the command line, under the sanitizer build, find no traceback,
no sanitizer report and no disagreement; and the script would say so if they did."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import load_script

fuzz = load_script("fuzz_cli")


def test_a_short_fuzz_run_finds_nothing(solver_binary_asan: Path, tmp_path: Path) -> None:
    """The whole corpus and 30 mutations (a few seconds): 0 and 0 and 0, with both
    verdicts and every kind of command exercised."""
    found = fuzz.fuzz(seed=7, count=30, binary=solver_binary_asan, keep=tmp_path, quiet=True)
    assert found.tracebacks == [] and found.sanitizer == [] and found.disagreements == []
    assert found.readers["accepted"] >= 15 and found.readers["refused"] >= 40
    assert found.exits[0] >= 20 and found.exits[1] >= 40
    assert list(tmp_path.iterdir()) == []  # no input was kept: none found anything
    text = fuzz.summary(found, 7)
    assert "0 disagreements" in text and "0 tracebacks" in text
    assert "sanitizer reports: 0" in text


def test_a_traceback_is_reported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The runner tells a command that escaped with an exception from one that failed
    cleanly: the check is not blind."""
    code, said = fuzz.run_cli(["inspect", str(tmp_path / "missing.alpha")])
    assert code == 2 and "Traceback" not in said
    code, said = fuzz.run_cli(["show", "sample", "--perspective"])
    assert code == 2
    import atepomdp.cli.inspect as inspect_command

    monkeypatch.setattr(inspect_command, "_inspect_alpha", lambda *a: 1 / 0)  # a crash
    path = tmp_path / "x.alpha"
    path.write_text("0\n1 2\n\n")
    code, said = fuzz.run_cli(["inspect", str(path)])
    assert code == -1 and "ZeroDivisionError" in said
