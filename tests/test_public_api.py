"""The Python API as a user meets it: top-level names, inputs as plain lists or arrays,
output folders checked before a solve, the methods a binary has, endless solves named."""

from __future__ import annotations

import importlib
import re
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli

import atepomdp as ap
from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.ate.model import AteModel
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import (
    AtepomdpError,
    EndlessSolveWarning,
    ModelError,
    SolverError,
    SolverOptionError,
)
from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.solver.binary import KNOWN_METHODS, METHODS, implemented_methods
from atepomdp.solver.pomdpsolve import PomdpSolve, _has_zero_closed_set


def test_every_public_name_is_the_owning_modules_object() -> None:
    """`ap.X` is the very object of the module that owns X, and __all__ lists them all."""
    assert sorted(ap.__all__) == sorted([*ap._PUBLIC, *ap._MODULES, "__version__"])
    for name, module in ap._PUBLIC.items():
        assert getattr(ap, name) is getattr(importlib.import_module(module), name)
    assert ap.examples.tiger is tiger
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = ap.nothing


def test_top_level_solve_in_one_line(solver_binary: Path, tmp_path: Path) -> None:
    path = tmp_path / "tiger.POMDP"
    ap.write_pomdp(ap.examples.tiger(), path)
    solution = ap.PomdpSolve(horizon=1, binary=solver_binary).solve(ap.read_pomdp(path))
    # one step: listening (-1) beats either door (-45) at the uniform belief
    assert solution.policy.value(np.full(2, 0.5)) == pytest.approx(-1.0)


def test_vendored_methods_are_what_its_help_lists(solver_binary: Path) -> None:
    """The CLI's and the bridge's list of methods is the vendored build's, no more."""
    assert implemented_methods(solver_binary) == METHODS
    assert set(METHODS) <= set(KNOWN_METHODS)


@pytest.mark.parametrize("method", sorted(set(KNOWN_METHODS) - set(METHODS)))
def test_method_the_binary_lacks_is_refused_before_running(
    solver_binary: Path, method: str
) -> None:
    with pytest.raises(SolverOptionError, match=f"{method!r} is not implemented by .*implements"):
        PomdpSolve(method, horizon=2, binary=solver_binary).solve(tiger())


@pytest.mark.parametrize("method", sorted(set(KNOWN_METHODS) - set(METHODS)))
def test_vendored_binary_refuses_methods_it_lacks(solver_binary: Path, method: str, tmp_path):
    """Never one method run under another's name."""
    path = tmp_path / "tiger.POMDP"
    write_pomdp(tiger(), path)
    done = subprocess.run(
        [str(solver_binary), "-pomdp", str(path), "-method", method, "-horizon", "2"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode != 0
    assert "method" in done.stderr
    assert not list(tmp_path.glob("*.alpha"))


def test_stop_delta_reaches_the_binary(solver_binary: Path) -> None:
    """A looser stop_delta stops tiger (γ = 0.95) in fewer epochs than the default."""
    loose = PomdpSolve(binary=solver_binary, stop_delta=1e-2).solve(tiger(0.95))
    tight = PomdpSolve(binary=solver_binary).solve(tiger(0.95))
    assert PomdpSolve(stop_delta=0.01).arguments()[-2:] == ["-stop_delta", "0.01"]
    assert loose.converged and tight.converged
    assert len(loose.epochs) < len(tight.epochs)


def test_terminal_values_as_an_array(solver_binary: Path) -> None:
    """One step with terminal values V0 = (5, 7): V1(b) = max_a R(b,a) + γ Σ_s' P(s'|b,a) V0,
    as all observations together sum out."""
    model = tiger(0.75)
    v0 = np.array([5.0, 7.0])
    b = np.array([0.3, 0.7])
    expected = max(b @ model.R[a] + model.discount * (b @ model.T[a] @ v0) for a in range(3))
    for terminal in (v0, v0.tolist(), v0[None, :]):
        solution = PomdpSolve(horizon=1, binary=solver_binary, terminal_values=terminal).solve(
            model
        )
        assert solution.policy.value(b) == pytest.approx(expected, abs=1e-9)
    with pytest.raises(SolverOptionError, match="3 values for a model of 2 states"):
        PomdpSolve(horizon=1, binary=solver_binary, terminal_values=[1.0, 2.0, 3.0]).solve(model)
    with pytest.raises(SolverOptionError, match="terminal_values"):
        PomdpSolve(terminal_values=[["a", "b"]])


def test_model_from_nested_lists_equals_the_array_model() -> None:
    ref = tiger()
    listed = TabularPOMDP(
        tuple(ref.states),
        ref.actions,
        ref.observations,
        ref.T.tolist(),
        ref.O.tolist(),
        ref.R.tolist(),
        1,
        ref.start.tolist(),
    )
    listed.validate()
    assert isinstance(listed.T, np.ndarray) and listed.discount == 1.0
    assert isinstance(listed.states, list)
    for field in ("T", "O", "R", "start"):
        np.testing.assert_array_equal(getattr(listed, field), getattr(ref, field))


def test_model_field_that_is_not_numbers_is_named() -> None:
    ref = tiger()
    with pytest.raises(ModelError, match=r"^O is not an array of numbers"):
        TabularPOMDP(ref.states, ref.actions, ref.observations, ref.T, "x", ref.R, 0.9, ref.start)
    with pytest.raises(ModelError, match=r"^states must be a list of names"):
        TabularPOMDP("s0", ref.actions, ref.observations, ref.T, ref.O, ref.R, 0.9, ref.start)


def absorbing() -> TabularPOMDP:
    """One state, one action, nothing earned: value iteration at γ = 1 stops at once."""
    return TabularPOMDP(["s"], ["a"], ["z"], [[[1.0]]], [[[1.0]]], [[0.0]], 1.0, [1.0])


def sample_ate() -> AteModel:
    """The Sample layout's start-perspective D model (γ = 1, an absorbing terminal)."""
    return build_ate_model(learn_behaviours(layouts.load("sample")), "H", variant="D")


def failing_binary(folder: Path) -> Path:
    """A program that exits 3 at once: the solve fails, after the bridge's checks."""
    path = folder / "pomdp-solve"
    path.write_text("#!/bin/sh\nexit 3\n")
    path.chmod(0o755)
    return path


def test_discount_one_without_an_absorbing_end_warns(tmp_path: Path) -> None:
    """Tiger at γ = 1 pays every step forever: warned before the run starts."""
    with (
        pytest.warns(EndlessSolveWarning, match="discount 1 without a horizon"),
        pytest.raises(SolverError, match="exit 3"),
    ):
        PomdpSolve(binary=failing_binary(tmp_path)).solve(tiger(1.0))


def test_absorbing_ends_a_horizon_or_a_discount_silence_the_warning(solver_binary: Path) -> None:
    """A zero-reward state that cannot be left (the ATE models' terminal) lets γ = 1 stop."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert PomdpSolve(binary=solver_binary).solve(absorbing()).converged
        PomdpSolve(horizon=3, binary=solver_binary).solve(tiger(1.0))
        PomdpSolve(binary=solver_binary, discount=0.5).solve(absorbing())
        PomdpSolve(horizon=2, binary=solver_binary, controller=False).solve(sample_ate().pomdp)
        assert _has_zero_closed_set(sample_ate().pomdp)
    # a state that pays nothing but leads to one that pays: no absorbing end
    chain = TabularPOMDP(
        ["a", "b"], ["go"], ["z"], [[[0.0, 1.0], [0.0, 1.0]]], [[[1.0], [1.0]]],
        [[0.0, -1.0]], 1.0, [1.0, 0.0],
    )  # fmt: skip
    assert not _has_zero_closed_set(chain)


def test_cli_prints_the_endless_warning_as_one_line(tmp_path: Path) -> None:
    path = tmp_path / "tiger1.POMDP"
    write_pomdp(tiger(1.0), path)
    binary = failing_binary(tmp_path)
    rc, _, err = run_cli(["solve", str(path), "--pomdp-solve", str(binary)])
    assert rc == 1
    warning, error = err.splitlines()[:2]
    assert re.fullmatch(r"Warning: discount 1 without a horizon[^\n]*", warning)
    assert error.startswith("Error: pomdp-solve failed (exit 3)")


def test_missing_output_folder_fails_before_solving(tmp_path: Path) -> None:
    """The folder is checked first: with a binary that does not exist, the error is still
    the folder's, and no temporary file is named."""
    path = tmp_path / "tiger.POMDP"
    write_pomdp(tiger(), path)
    missing = tmp_path / "missing" / "dir" / "x"
    rc, _, err = run_cli(
        ["solve", str(path), "--out", str(missing), "--pomdp-solve", str(tmp_path / "none")]
    )
    assert rc == 1
    assert f"the folder {missing.parent} does not exist" in err
    assert ".alpha." not in err and "pomdp-solve not found" not in err


def test_solution_write_names_the_missing_folder(solver_binary: Path, tmp_path: Path) -> None:
    solution = PomdpSolve(horizon=1, binary=solver_binary).solve(tiger())
    with pytest.raises(AtepomdpError, match=r"the folder .*nowhere does not exist"):
        solution.write(tmp_path / "nowhere" / "x")
    assert not list(tmp_path.rglob("*.alpha*"))
    written = solution.write(tmp_path / "x")
    assert [p.name for p in written] == ["x.alpha", "x.pg"]
