"""`atepomdp solve`: output files, the summary it prints, and its exit statuses (0/1/2),
run in-process through the real entry point against a fake solver and the vendored one."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from atepomdp.cli import main

FAKE = """#!{python}
import os, shutil, sys
opts = dict(zip(sys.argv[1::2], sys.argv[2::2]))
print("Epoch: 1...9 vectors in 0.01 secs. (0.01 total) (err=inf)")
shutil.copy(os.environ["FAKE_ALPHA"], opts["-o"] + ".alpha")
shutil.copy(os.environ["FAKE_PG"], opts["-o"] + ".pg")
"""


@pytest.fixture
def fake(tmp_path: Path, reference_dir: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fake pomdp-solve answering with the original's converged tiger.aaai files."""
    binary = tmp_path / "fake-pomdp-solve"
    binary.write_text(FAKE.format(python=sys.executable))
    binary.chmod(0o755)
    out = reference_dir / "out" / "tiger.aaai"
    monkeypatch.setenv("FAKE_ALPHA", str(out / "incprune.alpha"))
    monkeypatch.setenv("FAKE_PG", str(out / "incprune.pg"))
    monkeypatch.delenv("ATEPOMDP_POMDP_SOLVE", raising=False)
    return binary


@pytest.fixture
def tiger_copy(tmp_path: Path, reference_dir: Path) -> Path:
    """tiger.aaai.POMDP copied into a scratch folder (outputs land beside it)."""
    target = tmp_path / "work" / "tiger.POMDP"
    target.parent.mkdir()
    shutil.copy(reference_dir / "problems" / "tiger.aaai.POMDP", target)
    return target


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run `atepomdp ARGV`; its exit status, stdout and stderr."""
    with pytest.raises(SystemExit) as done:
        main(argv)
    out, err = capsys.readouterr()
    return int(done.value.code or 0), out, err


def test_writes_files_and_prints_the_summary(
    fake: Path,
    tiger_copy: Path,
    tmp_path: Path,
    reference_dir: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    prefix = tmp_path / "results" / "tiger"
    prefix.parent.mkdir()
    code, out, err = run(
        ["solve", str(tiger_copy), "--pomdp-solve", str(fake), "--out", str(prefix)], capsys
    )
    assert code == 0, err
    reference = reference_dir / "out" / "tiger.aaai"
    assert (prefix.parent / "tiger.alpha").read_text() == (reference / "incprune.alpha").read_text()
    assert (prefix.parent / "tiger.pg").read_text() == (reference / "incprune.pg").read_text()
    assert "vectors: 9" in out
    # tiger.aaai has no start: line, so the start belief is uniform; the listen vector
    # 1.9334389852984894 is best there (the original's file)
    assert "value at the start belief: 1.933438985" in out
    assert "best action at the start belief: listen" in out
    assert "epochs: 1 (converged)" in out
    assert "time: " in out
    assert err == ""  # not a terminal: no progress lines


def test_progress_lines_on_a_terminal(
    fake: Path,
    tiger_copy: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code, out, err = run(["solve", str(tiger_copy), "--pomdp-solve", str(fake)], capsys)
    assert code == 0
    assert err == "epoch 1: 9 vectors in 0.01 s\n"
    assert "epoch 1:" not in out


def test_default_prefix_is_beside_the_file(
    fake: Path, tiger_copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(["solve", str(tiger_copy), "--pomdp-solve", str(fake)], capsys)
    assert code == 0, err
    assert sorted(p.name for p in tiger_copy.parent.iterdir()) == [
        "tiger.POMDP",
        "tiger.alpha",
        "tiger.pg",
    ]


def test_quiet_prints_results_only(
    fake: Path, tiger_copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = run(["-q", "solve", str(tiger_copy), "--pomdp-solve", str(fake)], capsys)
    assert code == 0
    assert "vectors: 9" in out and "wrote" not in out


def test_missing_binary_is_exit_1_without_traceback(
    tiger_copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(
        ["solve", str(tiger_copy), "--pomdp-solve", str(tmp_path / "no-such-solver")], capsys
    )
    assert code == 1
    assert err.startswith("Error: pomdp-solve not found")
    assert "Traceback" not in err + out
    assert not (tiger_copy.parent / "tiger.alpha").exists()


def test_malformed_file_is_exit_1_with_its_location(
    fake: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.POMDP"
    bad.write_text(
        "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 7 1.0\n"
    )
    code, _, err = run(["solve", str(bad), "--pomdp-solve", str(fake)], capsys)
    assert code == 1
    assert f"{bad}:6:" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--horizon", "0"], "--horizon"),
        (["--method", "simplex"], "--method"),
        (["--time-limit", "0"], "--time-limit"),
        (["--fg-type", "cube"], "--fg-type"),
        (["--bogus"], "--bogus"),
    ],
)
def test_usage_errors_are_exit_2(
    fake: Path, tiger_copy: Path, args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(["solve", str(tiger_copy), "--pomdp-solve", str(fake), *args], capsys)
    assert code == 2
    assert message in err


def test_missing_input_file_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(["solve", str(tmp_path / "absent.POMDP")], capsys)
    assert code == 2
    assert "absent.POMDP" in err


def test_vendored_solver_end_to_end(
    solver_binary: Path, tiger_copy: Path, reference_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(
        ["solve", str(tiger_copy), "--horizon", "10", "--pomdp-solve", str(solver_binary)], capsys
    )
    assert code == 0, err
    assert "vectors: 29" in out  # the original's count at horizon 10
    assert "epochs: 10 (reached the horizon)" in out
    assert (tiger_copy.parent / "tiger.pg").is_file()
