"""`atepomdp solve`: output files, the summary it prints, and its exit statuses (0/1/2),
run in-process through the real entry point against a fake solver and the vendored one."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from helpers import problem, run_cli

from atepomdp.formats.alpha import read_alpha

#: A fake pomdp-solve: one epoch, then the vendored solver's converged tiger solution.
FAKE = """print("Epoch: 1...9 vectors in 0.01 secs. (0.01 total) (err=inf)")
answer()
"""


@pytest.fixture
def fake(fake_solver) -> Path:
    """A fake pomdp-solve answering with the vendored solver's converged tiger files."""
    return fake_solver(FAKE)


@pytest.fixture
def tiger_copy(tmp_path: Path) -> Path:
    """Our tiger.POMDP copied into a scratch folder (outputs land beside it)."""
    target = tmp_path / "work" / "tiger.POMDP"
    target.parent.mkdir()
    shutil.copy(problem("tiger"), target)
    return target


def answer_alpha(tiger_solution: Path) -> str:
    """The text of the `.alpha` the fake answers with."""
    return Path(f"{tiger_solution}.alpha").read_text()


def test_writes_files_and_prints_the_summary(
    fake: Path,
    tiger_copy: Path,
    tmp_path: Path,
    tiger_solution: Path,
) -> None:
    prefix = tmp_path / "results" / "tiger"
    prefix.parent.mkdir()
    code, out, err = run_cli(
        ["solve", str(tiger_copy), "--pomdp-solve", str(fake), "--out", str(prefix)]
    )
    assert code == 0, err
    for suffix in ("alpha", "pg"):
        answer = Path(f"{tiger_solution}.{suffix}").read_text()
        assert (prefix.parent / f"tiger.{suffix}").read_text() == answer
    # the answer's vectors, read here from its text; the start belief is uniform
    lines = [line.split() for line in answer_alpha(tiger_solution).splitlines() if line]
    actions = [int(line[0]) for line in lines[0::2]]
    values = np.array([[float(v) for v in line] for line in lines[1::2]]) @ [0.5, 0.5]
    assert f"vectors: {len(actions)}\n" in out
    assert f"value at the start belief: {values.max():.10g}\n" in out
    best = ["listen", "open-left", "open-right"][actions[int(np.argmax(values))]]
    assert best == "listen"  # unsure where the tiger is: listen
    assert f"best action at the start belief: {best}" in out
    assert "epochs: 1 (converged)" in out
    assert "time: " in out
    assert err == ""  # not a terminal: no progress lines


def test_progress_lines_on_a_terminal(fake: Path, tiger_copy: Path) -> None:
    code, out, err = run_cli(["solve", str(tiger_copy), "--pomdp-solve", str(fake)], terminal=True)
    assert code == 0
    assert err == "epoch 1: 9 vectors in 0.01 s\n"
    assert "epoch 1:" not in out


def test_default_prefix_is_beside_the_file(fake: Path, tiger_copy: Path) -> None:
    code, _, err = run_cli(["solve", str(tiger_copy), "--pomdp-solve", str(fake)])
    assert code == 0, err
    assert sorted(p.name for p in tiger_copy.parent.iterdir()) == [
        "tiger.POMDP",
        "tiger.alpha",
        "tiger.pg",
    ]


def test_quiet_prints_results_only(fake: Path, tiger_copy: Path) -> None:
    code, out, _ = run_cli(["-q", "solve", str(tiger_copy), "--pomdp-solve", str(fake)])
    assert code == 0
    assert "vectors: " in out and "wrote" not in out


def test_missing_binary_is_exit_1_without_traceback(tiger_copy: Path, tmp_path: Path) -> None:
    code, out, err = run_cli(
        ["solve", str(tiger_copy), "--pomdp-solve", str(tmp_path / "no-such-solver")]
    )
    assert code == 1
    assert err.startswith("Error: pomdp-solve not found")
    assert "Traceback" not in err + out
    assert not (tiger_copy.parent / "tiger.alpha").exists()


def test_malformed_file_is_exit_1_with_its_location(fake: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.POMDP"
    bad.write_text(
        "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 7 1.0\n"
    )
    code, _, err = run_cli(["solve", str(bad), "--pomdp-solve", str(fake)])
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
    fake: Path, tiger_copy: Path, args: list[str], message: str
) -> None:
    code, _, err = run_cli(["solve", str(tiger_copy), "--pomdp-solve", str(fake), *args])
    assert code == 2
    assert message in err


def test_missing_input_file_is_exit_2(tmp_path: Path) -> None:
    code, _, err = run_cli(["solve", str(tmp_path / "absent.POMDP")])
    assert code == 2
    assert "absent.POMDP" in err


def test_vendored_solver_end_to_end(solver_binary: Path, tiger_copy: Path) -> None:
    code, out, err = run_cli(
        ["solve", str(tiger_copy), "--horizon", "10", "--pomdp-solve", str(solver_binary)]
    )
    assert code == 0, err
    written = read_alpha(tiger_copy.parent / "tiger.alpha")
    assert f"vectors: {len(written.vectors)}\n" in out
    assert f"value at the start belief: {written.values([0.5, 0.5])[0]:.10g}\n" in out
    assert "epochs: 10 (reached the horizon)" in out
    assert (tiger_copy.parent / "tiger.pg").is_file()


@pytest.mark.reference
def test_vendored_solver_end_to_end_like_the_original(
    solver_binary: Path, tiger_copy: Path, reference_dir: Path
) -> None:
    """At horizon 10 our tiger has as many vectors as the original's tiger.aaai run."""
    code, out, err = run_cli(
        ["solve", str(tiger_copy), "--horizon", "10", "--pomdp-solve", str(solver_binary)]
    )
    assert code == 0, err
    original = read_alpha(reference_dir / "out" / "tiger.aaai" / "incprune_h10.alpha")
    assert f"vectors: {len(original.vectors)}\n" in out
