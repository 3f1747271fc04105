"""`atepomdp inspect`: .POMDP, .alpha and .pg files, checked against counts taken from
the files' text here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from helpers import BAD_POMDP, problem, run_cli, run_solver


def test_inspect_prints_built_models_back(tmp_path: Path) -> None:
    """Every file of `build sample`: its state count and the trajectories of its header."""
    assert run_cli(["-q", "build", "sample", "--out", str(tmp_path)])[0] == 0
    for perspective, states, n_traj in [
        ("H", 25, 4),
        ("A", 23, 3),
        ("B", 23, 3),
        ("C", 23, 3),
        ("D", 23, 3),
    ]:
        rc, out, err = run_cli(["inspect", str(tmp_path / f"sample-D-{perspective}.POMDP")])
        assert rc == 0, err
        assert f"states: {states} " in out
        assert f"perspective: {perspective}" in out
        assert f"trajectories ({n_traj}):" in out
        assert "validation: ok" in out
    rc, out, _ = run_cli(["inspect", str(tmp_path / "sample-D-H.POMDP")])
    assert "t1 A: left left up up collect" in out
    assert "start belief (4 of 25 states): t1_A_0 0.25" in out
    # wait: one successor per state; 4 task actions: one each -> 5 x 25 non-zeros
    assert "T: 125 non-zero of 3125" in out


def test_inspect_tiger() -> None:
    """Our tiger: identity + two uniform T blocks, 12 O entries, uniform start."""
    rc, out, _ = run_cli(["inspect", str(problem("tiger"))])
    assert rc == 0
    assert "states: 2  actions: 3  observations: 2" in out
    assert "T: 10 non-zero of 12" in out and "O: 12 non-zero of 12" in out
    assert "tiger-left 0.5, tiger-right 0.5" in out
    assert "trajectories: none named in the header" in out


def _alpha_text(path: Path) -> tuple[list[int], np.ndarray]:
    """The action and vector lines of an .alpha file, read here independently."""
    lines = [line.split() for line in path.read_text().splitlines() if line.strip()]
    actions = [int(line[0]) for line in lines[0::2]]
    return actions, np.array([[float(v) for v in line] for line in lines[1::2]])


def test_inspect_alpha_with_its_model(tiger_solution: Path) -> None:
    """The vendored solver's tiger solution: its vector count, counts per action and value
    at (0.5, 0.5), all as its text says."""
    alpha = Path(f"{tiger_solution}.alpha")
    actions, vectors = _alpha_text(alpha)
    rc, out, err = run_cli(["inspect", str(alpha), "--pomdp", str(problem("tiger"))])
    assert rc == 0, err
    assert f"vectors: {len(actions)}  states: 2" in out
    names = ["listen", "open-left", "open-right"]
    counts = ", ".join(f"{names[a]} {actions.count(a)}" for a in sorted(set(actions)))
    assert f"per action: {counts}" in out
    values = vectors @ np.array([0.5, 0.5])
    best = names[actions[int(np.argmax(values))]]
    assert f"value {values.max():.6g}, best action {best}" in out
    assert f"values: {vectors.min():.6g} to {vectors.max():.6g}" in out


def test_inspect_pg_counts_impossible_observations(
    solver_binary: Path, sample_ate_file: Path, tmp_path: Path
) -> None:
    """The Sample ATE model at horizon 3 (after a task action only `none` can be seen):
    as many nodes as the `.pg` has lines, as many `-` as its text has."""
    argv = [str(solver_binary), "-pomdp", str(sample_ate_file), "-o", str(tmp_path / "h3")]
    proc, _ = run_solver([*argv, "-horizon", "3"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    pg = tmp_path / "h3.pg"
    nodes = len(pg.read_text().splitlines())
    dashes = pg.read_text().split().count("-")
    rc, out, _ = run_cli(["inspect", str(pg)])
    assert rc == 0
    assert f"nodes: {nodes}  observations: 6" in out
    assert f"impossible observations: {dashes} of {nodes * 6}" in out and dashes > 0


def test_errors(tiger_solution: Path, tmp_path: Path) -> None:
    """A located message for a bad file (1), a usage error for an unknown kind (2), a
    mismatched --pomdp (1); never a traceback."""
    bad = BAD_POMDP / "undefined_state.POMDP"
    line = bad.read_text().split()[2].split(":")[0]  # `# expect LINE:COL ...`
    rc, _, err = run_cli(["inspect", str(bad)])
    assert rc == 1 and f"{bad}:{line}:" in err and "Traceback" not in err
    other = tmp_path / "notes.txt"
    other.write_text("x")
    rc, _, err = run_cli(["inspect", str(other)])
    assert rc == 2 and "not a .POMDP, .alpha or .pg file" in err
    alpha = Path(f"{tiger_solution}.alpha")
    rc, _, err = run_cli(["inspect", str(alpha), "--pomdp", str(problem("maze-4x3"))])
    assert rc == 1 and "2 values per vector but the model has 11 states" in err
    rc, _, err = run_cli(["inspect", str(tmp_path / "missing.POMDP")])
    assert rc == 2 and "Traceback" not in err


def test_help() -> None:
    """--help works and names --pomdp."""
    rc, out, _ = run_cli(["inspect", "--help"])
    assert rc == 0 and "--pomdp" in out
