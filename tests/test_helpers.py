"""The tests' own tools, checked so that the tests leaning on them mean something:
brute-force expectimax on cases worked out by hand, the in-process CLI runner, the fake
solver and the isolated solver cache."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from helpers import Expectimax, run_cli

from atepomdp import __version__
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.solver.cache import SolutionCache, default_root

# --------------------------------------------------------------------------- Expectimax


def test_expectimax_on_tiger_by_hand() -> None:
    """Tiger at γ = 0.75 from the uniform belief. h = 1: listening costs 1, a door is
    worth ½·10 − ½·100 = −45. h = 2: after any growl (0.85 : 0.15) listening is still best
    (a door is worth at most 8.5 − 15), so listen = −1 + 0.75·(−1) = −1.75 and a door
    = −45 + 0.75·V_1(uniform) = −45.75. h = 3: after a growl, listening again is worth
    −1 + 0.75·(4.975 − 0.255) = 2.54 (unnormalised: a second growl on the same side makes
    the other door worth 7.225 − 2.25, the opposite one leaves −0.255), so V_3 = −1 +
    0.75·2.54 = 0.905."""
    brute = Expectimax(tiger(0.75))
    uniform = np.array([0.5, 0.5])
    assert brute.q_values(uniform, 1)[0] == pytest.approx([-1.0, -45.0, -45.0])
    assert brute.q_values(uniform, 2)[0] == pytest.approx([-1.75, -45.75, -45.75])
    assert brute.value(np.array([0.85, 0.15]), 2) == pytest.approx(2.54)
    assert brute.value(uniform, 3) == pytest.approx(0.905)
    assert brute.q_values(uniform, 3)[0] == pytest.approx([0.905, -46.3125, -46.3125])
    assert brute.value(uniform, 0) == 0.0


def test_expectimax_on_a_hand_solved_chain() -> None:
    """One trajectory of two moves (s0 -> s1 -> s2 -> terminal) and a wrong-task trajectory
    (u0): waiting costs 1, naming the task pays 10 in its states and -10 elsewhere."""
    states = ["s0", "s1", "s2", "u0", "terminal"]
    T = np.zeros((2, 5, 5))
    T[0, 0, 1] = T[0, 1, 2] = T[0, 2, 4] = T[0, 3, 4] = T[0, 4, 4] = 1.0
    T[1, :, 4] = 1.0
    O = np.zeros((2, 5, 2))  # noqa: E741 - the conventional name
    O[:, :, 1] = 1.0  # everything observes "none"...
    O[0, 1] = O[0, 2] = [1.0, 0.0]  # ...except arriving in s1, s2 by waiting: "step"
    R = np.array([[-1, -1, -1, -1, 0], [10, 10, 10, -10, 0]], dtype=float)
    model = TabularPOMDP(
        states, ["wait", "name"], ["step", "none"], T, O, R, 1.0, np.array([0.5, 0, 0, 0.5, 0])
    )
    brute = Expectimax(model)
    # at (s0 or u0): naming now is worth 0; waiting (-1) reveals the task: then naming pays
    # 10 with probability 1/2 (the other half ends in terminal): -1 + 0.5 * 10 = 4
    assert brute.values(np.array([0.5, 0, 0, 0.5, 0]), 2)[0] == pytest.approx(4.0)
    assert brute.values(np.array([0.5, 0, 0, 0.5, 0]), 1)[0] == pytest.approx(0.0)
    assert brute.values(np.array([0, 0, 0, 0, 1.0]), 5)[0] == pytest.approx(0.0)
    # homogeneity: a belief scaled by c has value c V
    b = np.array([0.2, 0.3, 0.1, 0.4, 0.0])
    assert brute.values(3 * b, 3)[0] == pytest.approx(3 * brute.values(b, 3)[0])


def test_expectimax_on_twins_that_cannot_be_told_apart() -> None:
    """Two one-move trajectories with the same move: naming one is worth 0 (half right,
    half wrong); waiting costs 1 and reveals nothing, so V = 0 at every horizon ≥ 1."""
    T = np.zeros((2, 5, 5))
    T[0, 0, 1] = T[0, 2, 3] = T[0, 1, 4] = T[0, 3, 4] = T[0, 4, 4] = 1.0
    T[1, :, 4] = 1.0
    O = np.zeros((2, 5, 2))  # noqa: E741 - the conventional name
    O[:, :, 1] = 1.0
    O[:, [1, 3], 0], O[:, [1, 3], 1] = 1.0, 0.0
    R = np.array([[-1, -1, -1, -1, 0], [10, 10, -10, -10, 0]], dtype=float)
    names = ["s0", "s1", "s2", "s3", "terminal"]
    start = np.array([0.5, 0, 0.5, 0, 0])
    brute = Expectimax(TabularPOMDP(names, ["wait", "name"], ["step", "none"], T, O, R, 1.0, start))
    assert brute.value(np.array([0.5, 0, 0.5, 0, 0]), 3) == pytest.approx(0.0)
    assert brute.value(np.array([1.0, 0, 0, 0, 0]), 3) == pytest.approx(10.0)
    assert brute.value(np.array([0.5, 0, 0.5, 0, 0]), 0) == 0.0
    # from s0 or s2 at 3:1, naming pays 0.75 * 10 - 0.25 * 10 = 5 (homogeneous in scale)
    assert brute.value(np.array([3.0, 0, 1.0, 0, 0]), 2) == pytest.approx(4 * 5.0)


def test_a_batch_is_valued_as_its_rows_one_by_one() -> None:
    """The batch recursion and the memoised one-belief recursion give the same values."""
    model = tiger(0.95)
    beliefs = np.random.default_rng(7).dirichlet(np.ones(2), size=40)
    together = Expectimax(model).values(beliefs, 4)
    brute = Expectimax(model)
    alone = [brute.value(b, 4) for b in beliefs]
    assert together == pytest.approx(alone, rel=1e-12)
    assert Expectimax(model).q_values(beliefs, 4).max(axis=1) == pytest.approx(together)


# --------------------------------------------------------------------------- run_cli


def test_run_cli_gives_the_exit_status_and_both_streams() -> None:
    assert run_cli(["--version"]) == (0, f"atepomdp, version {__version__}\n", "")
    code, out, err = run_cli(["no-such-command"])
    assert code == 2 and out == ""
    assert "No such command 'no-such-command'" in err


def test_run_cli_shows_a_user_mistake_as_the_console_script_does(tmp_path: Path) -> None:
    """A runtime failure is one located line on stderr and exit 1, as `atepomdp` prints it;
    a usage mistake is exit 2."""
    bad = tmp_path / "bad.POMDP"
    bad.write_text(
        "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\n"
        "T: 0 : 0 : 7 1.0\n"  # line 6, column 12: a state that is not there
    )
    assert run_cli(["inspect", str(bad)]) == (
        1,
        "",
        f"Error: {bad}:6:12: state index 7 is out of range (there are 2 states)\n",
    )
    code, out, err = run_cli(["inspect", str(tmp_path / "missing.POMDP")])
    assert (code, out) == (2, "") and "does not exist" in err and "Traceback" not in err


# --------------------------------------------------------------------------- fake solver


def test_fake_solver_answers_with_the_tiger_solution(
    fake_solver, tiger_solution: Path, tmp_path: Path
) -> None:
    fake = fake_solver('print("said", args)\nanswer()\n')
    done = subprocess.run(
        [str(fake), "-o", str(tmp_path / "out")], capture_output=True, text=True, check=True
    )
    assert done.stdout == "said ['-o', '" + str(tmp_path / "out") + "']\n"
    for suffix in ("alpha", "pg"):
        answer = Path(f"{tiger_solution}.{suffix}").read_text()
        assert (tmp_path / f"out.{suffix}").read_text() == answer


# --------------------------------------------------------------------------- solver cache


def test_every_test_has_its_own_empty_solver_cache(
    isolated_cache: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    assert default_root() == isolated_cache
    assert SolutionCache().root == isolated_cache
    assert default_root() != Path.home() / ".cache" / "atepomdp"
    assert tmp_path_factory.getbasetemp() in isolated_cache.parents
    assert not any(isolated_cache.iterdir())
