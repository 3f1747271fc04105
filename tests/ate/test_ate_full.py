"""The full single ATE-POMDP (one model of every perspective): its sizes on every layout
from the layout's geometry, its names, state map and T/O/R semantics on Sample, the file
round trip, and the solved Sample (and 6x6) models' values against brute-force expectimax:
the D model at b_full / b_partial of every task set, and the D model and the S models of
several remaining-task sets (the full set among them) as `FullAtePolicies` builds and
solves them, at the beliefs a full robot starts from (`runtime_beliefs`). (The `--full`
build is checked in cli/test_cli_build.py.)

Trajectory lengths come from the layout alone: the grids have no walls, so a learned
trajectory is a shortest path (Manhattan distance) plus `collect`.
"""

from __future__ import annotations

import contextlib
import itertools
import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from helpers import Expectimax
from helpers import shipped_behaviours as behaviours

from atepomdp import layouts
from atepomdp.ate import AteModel, build_full_ate_model
from atepomdp.ate.bank import FullAtePolicies
from atepomdp.ate.beliefs import b_full, b_partial, runtime_beliefs
from atepomdp.ate.planning import grid
from atepomdp.errors import AteError, BeliefError
from atepomdp.formats import format_pomdp, parse_pomdp
from atepomdp.gridworld import manhattan
from atepomdp.solver.pomdpsolve import PomdpSolve


@cache
def full(name: str, variant: str = "D") -> AteModel:
    """The full model of one shipped layout."""
    return build_full_ate_model(behaviours(name), variant)


def expected_sizes(layout: layouts.Layout) -> tuple[int, int]:
    """(trajectories, states) from the geometry: every start to every object and every
    object to every other, each Manhattan distance + 1 moves; |S| = Σ(len + 1) + 1."""
    pairs = [(s, x) for s in layout.start_names for x in layout.tasks]
    pairs += [(p, x) for p in layout.tasks for x in layout.tasks if p != x]
    lengths = [manhattan(layout.cell_of(p), layout.cell_of(x)) + 1 for p, x in pairs]
    return len(pairs), sum(lengths) + len(pairs) + 1


# --------------------------------------------------------------------------- sizes


def test_sample_counts() -> None:
    """Sample: the dissertation's 16 trajectories (l. 538), 16 x 6 + 16 + 1 = 113 states
    (5 or 9 moves and a start state each, and one terminal)."""
    assert expected_sizes(layouts.load("sample")) == (16, 113)
    assert (len(full("sample").trajectories), full("sample").pomdp.n_states) == (16, 113)


@pytest.mark.parametrize("name", layouts.names())
@pytest.mark.parametrize("variant", ["D", "S"])
def test_every_layout_has_the_size_of_its_geometry(name: str, variant: str) -> None:
    """Trajectories, states, one task action per object and validity, on every layout."""
    layout = layouts.load(name)
    m = full(name, variant)
    assert (len(m.trajectories), m.pomdp.n_states) == expected_sizes(layout)
    assert m.pomdp.n_actions == len(layout.tasks) + 1
    assert list(m.tasks) == sorted(layout.tasks)
    assert m.perspectives == layout.perspectives()
    m.pomdp.validate()


# --------------------------------------------------------------------------- names, map


def test_sample_names_are_unique_and_say_perspective_task_k() -> None:
    m = full("sample")
    p = m.pomdp
    assert len(set(p.states)) == p.n_states
    assert p.states[:6] == [f"tH_A_{k}" for k in range(6)]  # H -> A: 4 moves + collect
    assert "tB_A_0" in p.states and "tA_A_0" not in p.states and p.states[-1] == "terminal"
    assert p.actions == ["wait", "human_A", "human_B", "human_C", "human_D"]
    assert full("sample", "S").pomdp.actions[1:] == [f"assist_{x}" for x in "ABCD"]
    manifest = json.loads(json.dumps(m.manifest()))
    for entry in manifest["states"][:-1]:
        assert entry["name"] == f"t{entry['perspective']}_{entry['task']}_{entry['k']}"
        assert m.state(entry["task"], entry["k"], entry["perspective"]) == entry["index"]
    last = manifest["states"][-1]
    assert last["name"] == "terminal" and last["perspective"] is None and last["task"] is None
    by_name = {s["name"]: s for s in manifest["states"]}
    # from B's corner (0, 4) to A (0, 0): four steps left, then collect in A's corner
    assert by_name["tB_A_0"]["cell"] == [0, 4] and by_name["tB_A_4"]["cell"] == [0, 0]
    assert by_name["tB_A_1"]["observation"] == "left"
    assert by_name["tB_A_5"]["observation"] == "collect"
    assert manifest["perspectives"] == ["H", "A", "B", "C", "D"]
    assert manifest["starts"] == ["H"]


def test_ambiguous_state_needs_the_perspective() -> None:
    m = full("sample")
    with pytest.raises(AteError, match="name the perspective"):
        m.state("A", 0)
    with pytest.raises(AteError, match="no trajectory from A"):
        m.state("A", 0, "A")
    with pytest.raises(AteError, match="no task"):
        build_full_ate_model(behaviours("sample"), tasks=["E"])
    with pytest.raises(AteError, match="no perspective"):
        build_full_ate_model(behaviours("sample"), perspectives=["Q"])


# --------------------------------------------------------------------------- semantics


def test_sample_transitions_observations_and_start() -> None:
    """wait walks each trajectory (the person's moves in order) to terminal; task actions
    end; arriving emits the move; the file's start is uniform over H's four k = 0 states."""
    m = full("sample")
    p = m.pomdp
    z = {name: i for i, name in enumerate(p.observations)}
    assert p.observations == ["up", "down", "left", "right", "collect", "none"]
    for t in m.trajectories:
        for k in range(len(t)):
            here, there = m.state(t.task, k, t.perspective), m.state(t.task, k + 1, t.perspective)
            assert p.T[m.WAIT, here, there] == 1.0
            assert np.all(p.O[:, there, z[t.moves[k].label]] == 1.0)
            assert np.all(p.T[1:, here, m.terminal] == 1.0)
        assert p.O[0, m.state(t.task, 0, t.perspective), z["none"]] == 1.0
        assert p.T[m.WAIT, m.state(t.task, len(t), t.perspective), m.terminal] == 1.0
    assert np.count_nonzero(p.T) == p.n_actions * p.n_states
    assert np.all(p.T[:, m.terminal, m.terminal] == 1.0)
    expected = np.zeros(p.n_states)
    expected[[p.state_index(f"tH_{x}_0") for x in "ABCD"]] = 0.25
    np.testing.assert_array_equal(p.start, expected)


def test_sample_rewards_are_per_task_whatever_the_perspective() -> None:
    """D: human_A right (+100) in tH_A_*, tB_A_*, tC_A_*, tD_A_*, wrong elsewhere. S:
    assist_X right where X is the first task by name that is neither the person's task
    nor the perspective's (collected) object. Wrong is -N x (100 + horizon): N = 112
    non-terminal states, horizon 9 + 2."""
    d, s = full("sample"), full("sample", "S")
    wrong = -112 * (100 + 11)
    for state, name in enumerate(d.pomdp.states[:-1]):
        perspective, task, _ = name[1:].split("_")
        assert d.pomdp.R[d.WAIT, state] == -1.0
        choice = next(x for x in "ABCD" if x not in (task, perspective))
        for x in "ABCD":
            assert d.pomdp.R[d.action_of(x), state] == (100.0 if x == task else wrong)
            assert s.pomdp.R[s.action_of(x), state] == (100.0 if x == choice else wrong)
    assert np.all(d.pomdp.R[:, d.terminal] == 0.0)


def test_run_time_beliefs() -> None:
    """With B, C, D left the person stands at H or A (A is collected): b_full covers every
    state of tH_B, tH_C, tH_D, tA_B, tA_C, tA_D and b_partial(1) their k = 1 states."""
    m = full("sample")
    names = m.pomdp.states
    b = b_full(m, ["B", "C", "D"])
    chosen = {names[i] for i in np.flatnonzero(b)}
    expected = {n for n in names[:-1] if n.split("_")[0] in ("tH", "tA") and n.split("_")[1] != "A"}
    assert chosen == expected and np.allclose(b[b > 0], 1 / len(expected))
    partial = b_partial(m, 1, ["B", "C", "D"])
    assert {names[i] for i in np.flatnonzero(partial)} == {
        f"t{p}_{x}_1" for p in "HA" for x in "BCD"
    }
    assert m.possible_perspectives() == ["H"]
    assert m.possible_perspectives(["D"]) == ["H", "A", "B", "C"]
    with pytest.raises(BeliefError):
        b_partial(m, 20)


def test_round_trip_through_the_pomdp_file(tmp_path: Path) -> None:
    for variant in ("D", "S"):
        p = full("sample", variant).pomdp
        back = parse_pomdp(format_pomdp(p))
        assert back.states == p.states and back.actions == p.actions
        assert back.observations == p.observations
        for a, b in ((back.T, p.T), (back.O, p.O), (back.R, p.R), (back.start, p.start)):
            np.testing.assert_allclose(a, b, atol=1e-9)


# --------------------------------------------------------------------------- solved values


def seeds(m: AteModel) -> dict[str, np.ndarray]:
    """b_full and every b_partial(k), for every non-empty set of remaining tasks."""
    named: dict[str, np.ndarray] = {}
    for r in range(1, len(m.tasks) + 1):
        for group in itertools.combinations(m.tasks, r):
            label = "".join(group)
            named[f"b_full[{label}]"] = b_full(m, group)
            longest = max(len(t) for t in m.trajectories if t.task in group)
            for k in range(longest + 1):
                with contextlib.suppress(BeliefError):  # no possible trajectory that long
                    named[f"b_partial({k})[{label}]"] = b_partial(m, k, group)
    return named


@pytest.mark.parametrize("name", ["sample", "6x6"])
def test_seeded_grid_values_equal_expectimax(name: str, solver_binary: Path) -> None:
    """The full D model solved by the grid method seeded with the run-time beliefs: its
    value at each of them is the expectimax value (to 1e-6)."""
    m = full(name)
    named = seeds(m)
    beliefs = np.vstack(list(named.values()))
    solution = PomdpSolve(
        "grid", horizon=m.horizon, binary=solver_binary, fg_type="search", fg_beliefs=beliefs
    ).solve(m.pomdp)
    ours = solution.policy.value(beliefs)
    p = m.pomdp
    brute = Expectimax(p)
    for (label, b), v in zip(named.items(), ours, strict=True):
        truth = brute.value(b, m.horizon)
        assert abs(v - truth) <= 1e-6 * max(1.0, abs(truth)), f"{label}: {v} vs {truth}"
    # sanity: certain of the task at H's first move, D names it at once
    point = np.zeros(p.n_states)
    point[m.state("A", 1, "H")] = 1.0
    assert brute.value(point, m.horizon) == pytest.approx(100.0)


#: S's remaining-task sets per layout (None: every task); D has one model for all of them
S_TASK_SETS = {
    "sample": [None, ("B", "C", "D"), ("A", "C"), ("D",)],
    "6x6": [None, ("B", "C", "D", "E"), ("A", "C", "E"), ("B", "D"), ("C",)],
}


@pytest.mark.parametrize("name", ["sample", "6x6"])
@pytest.mark.parametrize("variant", ["D", "S"])
def test_bank_values_at_the_robots_start_beliefs_equal_expectimax(
    name: str, variant: str, solver_binary: Path
) -> None:
    """The full models a `FullAtePolicies` bank builds and grid-solves (D: one; S: one per
    remaining-task set), each valued at every belief in `runtime_beliefs` (where the
    full robot starts): the expectimax value there (to 1e-6)."""
    bank = FullAtePolicies(
        behaviours(name), variant, solve=grid(cache=False, binary=str(solver_binary))
    )
    task_sets = S_TASK_SETS[name] if variant == "S" else [None]
    for tasks in task_sets:
        m, policy = bank.get(tasks)
        built = build_full_ate_model(behaviours(name), variant, tasks=tasks)
        assert format_pomdp(m.pomdp) == format_pomdp(built.pomdp)
        assert m.pomdp.discount == 1.0  # the expectimax below is undiscounted
        beliefs = runtime_beliefs(m)
        assert len(beliefs) > 0
        brute = Expectimax(m.pomdp)
        for i, (b, v) in enumerate(zip(beliefs, policy.value(beliefs), strict=True)):
            truth = brute.value(b, m.horizon)
            where = [m.pomdp.states[s] for s in np.flatnonzero(b)]
            assert abs(v - truth) <= 1e-6 * max(1.0, abs(truth)), (
                f"{variant} {tasks} belief {i} over {where}: {v} vs {truth}"
            )
        if variant == "S" and tasks is None:
            # certain the person is heading from H to A (the first preference): assist B,
            # the second, at once; waiting only costs
            point = np.zeros(m.pomdp.n_states)
            point[m.state("A", 1, "H")] = 1.0
            assert brute.value(point, m.horizon) == pytest.approx(100.0)
    assert len(bank) == len(task_sets)
