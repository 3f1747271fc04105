"""ATE-POMDP models: sizes, names and the T/O/R semantics of the dissertation's design
(§3.5), checked on a three-trajectory model (its figure 3.3) and on every layout."""

from __future__ import annotations

import json

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate import AteRewards, ate_model_from_trajectories, build_ate_model
from atepomdp.behaviours import Trajectory, learn_behaviours
from atepomdp.errors import AteError
from atepomdp.formats import format_pomdp
from atepomdp.gridworld import Move

U, D, L, R_, C = Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT, Move.COLLECT
# Figure 3.3: three arbitrary trajectories of seven actions
FIGURE_3_3 = {
    "X": (U, U, R_, D, R_, U, C),
    "Y": (R_, U, R_, U, U, R_, C),
    "Z": (R_, R_, U, R_, D, D, C),
}


def figure_3_3(variant: str = "D", **kwargs):
    """The ATE-POMDP of the figure's trajectories X, Y, Z (cells are not needed here)."""
    trajectories = [
        Trajectory("P", task, moves, tuple((0, k) for k in range(len(moves))))
        for task, moves in FIGURE_3_3.items()
    ]
    return ate_model_from_trajectories(trajectories, "P", variant, **kwargs)


def test_figure_3_3_names_and_sizes() -> None:
    """|S| = 3 x 7 + 3 + 1 = 25; names t{i}_{task}_{k}; observations in Move order."""
    m = figure_3_3()
    p = m.pomdp
    assert p.n_states == 25
    assert p.states[:8] == [f"t1_X_{k}" for k in range(8)]
    assert p.states[8] == "t2_Y_0" and p.states[-1] == "terminal"
    assert p.actions == ["wait", "human_X", "human_Y", "human_Z"]
    assert p.observations == ["up", "down", "right", "collect", "none"]
    assert m.state("Y", 3) == 11 and m.terminal == 24
    assert m.action_of("Z") == 3 and m.task_of(3) == "Z" and m.task_of(m.WAIT) is None
    assert m.horizon == 9 and p.discount == 1.0
    with pytest.raises(AteError):
        m.state("X", 8)


def test_figure_3_3_transitions_and_observations() -> None:
    """wait walks each trajectory to terminal; task actions end; arriving emits the move."""
    m = figure_3_3()
    p = m.pomdp
    z = {name: i for i, name in enumerate(p.observations)}
    for task, moves in FIGURE_3_3.items():
        for k in range(len(moves)):
            here, there = m.state(task, k), m.state(task, k + 1)
            assert p.T[m.WAIT, here, there] == 1.0
            for a in range(p.n_actions):
                assert p.O[a, there, z[moves[k].label]] == 1.0
            for other in FIGURE_3_3:
                assert p.T[m.action_of(other), here, m.terminal] == 1.0
        assert p.T[m.WAIT, m.state(task, len(moves)), m.terminal] == 1.0
        assert p.O[0, m.state(task, 0), z["none"]] == 1.0
    assert np.all(p.T[:, m.terminal, m.terminal] == 1.0)
    assert np.all(p.O[:, m.terminal, z["none"]] == 1.0)
    assert np.count_nonzero(p.T) == 25 + 3 * 25  # one successor per (action, state)


def test_figure_3_3_observations_narrow_the_belief() -> None:
    """From the start states, `right` rules out X and then `up` leaves only Y (fig. 3.4)."""
    m = figure_3_3()
    p = m.pomdp
    b = p.start.copy()
    for label in ("right", "up"):
        b = (b @ p.T[m.WAIT]) * p.O[m.WAIT, :, p.observation_index(label)]
        b /= b.sum()
    assert b[m.state("Y", 2)] == 1.0


def test_figure_3_3_rewards_dynamic() -> None:
    """D: wait -1, human_X +100 in X's states; wrong elsewhere, -N x (100 + horizon x 1)
    with N = 24 non-terminal states and horizon 7 + 2 (X, Y, Z have 7 actions); terminal 0."""
    m = figure_3_3()
    R = m.pomdp.R
    wrong = -24 * (100 + 9)
    for task in FIGURE_3_3:
        for k in range(8):
            s = m.state(task, k)
            assert R[m.WAIT, s] == -1.0
            for other in FIGURE_3_3:
                assert R[m.action_of(other), s] == (100.0 if other == task else wrong)
    assert np.all(R[:, m.terminal] == 0.0)
    assert any("-2616 = -24 states x (100 + horizon 9 x 1)" in line for line in m.pomdp.header)


def test_figure_3_3_rewards_static_with_preference() -> None:
    """S (the dissertation's rule): assist the first preference while the person is on
    another task, the second while it is on the first. Preference Z, X, Y: assist_Z is
    right in X's and Y's states, assist_X in Z's; everything else is wrong."""
    m = figure_3_3("S", preference=["Z", "X"])
    R = m.pomdp.R
    assert m.pomdp.actions == ["wait", "assist_X", "assist_Y", "assist_Z"]
    right = {"X": "Z", "Y": "Z", "Z": "X"}
    for task in FIGURE_3_3:
        for k in range(8):
            s = m.state(task, k)
            for other in FIGURE_3_3:
                expected = 100.0 if other == right[task] else -24 * (100 + 9)
                assert R[m.action_of(other), s] == expected
    assert np.all(R[:, m.terminal] == 0.0)
    default = figure_3_3("S").pomdp.R
    assert default[m.action_of("X"), m.state("Y", 0)] == 100.0  # by name: X is rank 0
    assert default[m.action_of("Y"), m.state("X", 0)] == 100.0


def test_reward_parameters_are_used_and_written() -> None:
    """Other reward values go into the arrays and into the file's header."""
    m = figure_3_3(rewards=AteRewards(wait=-2.0, correct=10.0, wrong=-10.0))
    assert m.pomdp.R[0, 0] == -2.0 and m.pomdp.R[1, 0] == 10.0 and m.pomdp.R[2, 0] == -10.0
    assert any("wait -2" in line and "human_X 10" in line for line in m.pomdp.header)


def test_start_belief_is_uniform_over_the_first_states() -> None:
    """The file's start belief: 1/3 on each t_i_0."""
    m = figure_3_3()
    expected = np.zeros(25)
    expected[[0, 8, 16]] = 1 / 3
    np.testing.assert_array_equal(m.pomdp.start, expected)


@pytest.mark.parametrize("name", layouts.names())
@pytest.mark.parametrize("variant", ["D", "S"])
def test_every_model_has_the_size_of_its_trajectories(name: str, variant: str) -> None:
    """|S| = sum |t_i| + n + 1 and |A| = n + 1 for every perspective; models validate."""
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
    for perspective in layout.perspectives():
        trajectories = behaviours.from_perspective(perspective)
        m = build_ate_model(behaviours, perspective, variant)
        n = len(trajectories)
        assert m.pomdp.n_states == sum(len(t) for t in trajectories) + n + 1
        assert m.pomdp.n_actions == n + 1
        assert m.tasks == sorted(t.task for t in trajectories)
        m.pomdp.validate()


def test_sample_dynamic_sizes() -> None:
    """Sample: 25 states from H (4 x 5 actions), 23 from each corner."""
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    sizes = [build_ate_model(behaviours, p).pomdp.n_states for p in layout.perspectives()]
    assert layout.perspectives() == ["H", "A", "B", "C", "D"]
    assert sizes == [25, 23, 23, 23, 23]


def test_tasks_subset_and_errors() -> None:
    """An S model over two remaining tasks holds only their trajectories and actions."""
    behaviours = learn_behaviours(layouts.load("sample"))
    m = build_ate_model(behaviours, "H", "S", tasks=["D", "B"])
    assert m.tasks == ["B", "D"] and m.pomdp.actions == ["wait", "assist_B", "assist_D"]
    assert m.pomdp.n_states == 5 + 5 + 2 + 1
    assert m.pomdp.R[m.action_of("B"), m.state("D", 0)] == 100.0  # B first, D second
    assert m.pomdp.R[m.action_of("D"), m.state("B", 0)] == 100.0
    with pytest.raises(AteError, match="no trajectory from H to E"):
        build_ate_model(behaviours, "H", "S", tasks=["E"])
    with pytest.raises(AteError, match="unknown ATE-POMDP variant"):
        build_ate_model(behaviours, "H", "Q")


def test_manifest_is_json_and_names_the_states() -> None:
    """The manifest maps state names to (task, k, cell) and lists the trajectories."""
    behaviours = learn_behaviours(layouts.load("sample"))
    m = build_ate_model(behaviours, "H")
    manifest = json.loads(json.dumps(m.manifest()))
    assert manifest["perspective"] == "H" and manifest["variant"] == "D"
    assert manifest["layout"] == "sample" and manifest["horizon"] == 7
    assert [t["task"] for t in manifest["trajectories"]] == ["A", "B", "C", "D"]
    first = manifest["trajectories"][0]
    assert first["cells"][0] == [2, 2] and first["moves"][-1] == "collect"
    by_name = {s["name"]: s for s in manifest["states"]}
    assert by_name["t1_A_0"]["k"] == 0 and by_name["t1_A_0"]["cell"] == [2, 2]
    assert by_name["terminal"]["task"] is None
    assert by_name["t2_B_5"]["observation"] == "collect"


def test_building_is_deterministic() -> None:
    """The same layout gives the same file, byte for byte."""
    a = format_pomdp(build_ate_model(learn_behaviours(layouts.load("7x7")), "H", "S").pomdp)
    b = format_pomdp(build_ate_model(learn_behaviours(layouts.load("7x7")), "H", "S").pomdp)
    assert a == b
