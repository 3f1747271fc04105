"""`atepomdp evaluate`: the summary against the solver's value, seeds, the CSV, and the
refusals (a horizon run's .pg is no controller, a missing solution)."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
from helpers import run_cli

from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import tiger


@pytest.fixture
def solved(tmp_path: Path, solver_binary) -> tuple[Path, Path]:
    """tiger.POMDP and its converged solution's prefix."""
    model = tmp_path / "tiger.POMDP"
    write_pomdp(tiger(), model)
    code, _, err = run_cli(["solve", str(model), "--out", str(tmp_path / "sol")])
    assert code == 0, err
    return model, tmp_path / "sol"


def _number(label: str, out: str) -> float:
    return float(re.search(rf"{label}: (-?[0-9.e+-]+)", out).group(1))


def test_evaluate_prints_the_mean_beside_the_solvers_value(solved, tmp_path):
    model, prefix = solved
    csv = tmp_path / "returns.csv"
    argv = ["evaluate", str(model), str(prefix), "--episodes", "200", "--horizon", "40"]
    code, out, err = run_cli([*argv, "--seed", "0", "--csv", str(csv)])
    assert code == 0, err
    interval = re.search(r"95% interval \[(-?[0-9.e+-]+), (-?[0-9.e+-]+)\]", out)
    low, high = float(interval.group(1)), float(interval.group(2))
    value = _number("solver's value at the start belief", out)
    assert low <= value <= high
    # the graph's exact value over the same 40 steps: short of V(b0) by at most the rest
    exact = _number("exact value of the policy graph", out)
    assert abs(exact - value) <= 0.75**40 * 100 / 0.25
    frame = pd.read_csv(csv)
    assert len(frame) == 200
    assert frame["return"].mean() == pytest.approx(_number("mean discounted return", out), rel=1e-5)
    code, again, _ = run_cli([*argv, "--seed", "0", "--follow", "graph", "--jobs", "2"])
    assert code == 0
    assert _number("mean discounted return", again) == _number("mean discounted return", out)


def test_a_horizon_runs_graph_is_refused_as_a_controller(tmp_path, solver_binary):
    model = tmp_path / "tiger.POMDP"
    write_pomdp(tiger(), model)
    code, _, _ = run_cli(["solve", str(model), "--horizon", "3", "--out", str(tmp_path / "h")])
    assert code == 0
    code, _, err = run_cli(["evaluate", str(model), str(tmp_path / "h"), "--follow", "graph"])
    assert code == 2
    assert "previous epoch" in err
    code, out, _ = run_cli(["evaluate", str(model), str(tmp_path / "h"), "--episodes", "5"])
    assert code == 0 and "exact value" not in out


def test_a_missing_solution_is_one_line_and_exit_1(solved, tmp_path):
    model, _ = solved
    code, _, err = run_cli(["evaluate", str(model), str(tmp_path / "nothing")])
    assert code == 1
    missing = tmp_path / "nothing"
    assert err.strip() == f"Error: {missing}.alpha: no such file (the solution prefix is {missing})"
