"""The initial beliefs b_partial and b_full, and the §4.1 belief traces (figs 4.1/4.2).

The three-trajectory model of figure 3.3 is built by hand from the dissertation's
definition of the ATE-POMDP (`helpers.HandBuiltAte`, not with ``atepomdp.ate``), so
``b_partial``/``b_full`` and the updater are checked against a model whose every number is
known. Its trajectories are chosen to satisfy every count §4.1 states: 25 states;
``b_partial`` from X_1: up keeps X, Y, Z, right leaves two, down leaves X_4; ``b_full``: 24
states, then up → 7, right → 4, down → 2, right → X_5.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import FIG_3_3, HandBuiltAte

from atepomdp.ate.beliefs import b_full, b_partial
from atepomdp.errors import BeliefError
from atepomdp.pomdp.belief import DiscreteUpdater, support


@pytest.fixture(scope="module")
def fig33() -> HandBuiltAte:
    return HandBuiltAte(FIG_3_3)


def test_fig33_model_has_25_states(fig33):
    assert len(fig33.pomdp.states) == 25


def test_b_partial_trace_is_figure_4_1(fig33):
    """From X_1: up keeps all three, right leaves X and Z, down leaves X_4 with certainty."""
    up = DiscreteUpdater(fig33.pomdp)
    b = b_partial(fig33, 1)
    names = fig33.pomdp.states
    assert support(b, names) == pytest.approx({"t1_X_1": 1 / 3, "t2_Y_1": 1 / 3, "t3_Z_1": 1 / 3})
    b = up.update(b, "wait", "up")
    assert set(support(b, names)) == {"t1_X_2", "t2_Y_2", "t3_Z_2"}
    b = up.update(b, "wait", "right")
    assert support(b, names) == pytest.approx({"t1_X_3": 0.5, "t3_Z_3": 0.5})
    b = up.update(b, "wait", "down")
    assert support(b, names) == pytest.approx({"t1_X_4": 1.0})


def test_b_full_trace_is_figure_4_2(fig33):
    """24 states at 1/24 each (0.0416), then 7, 4, 2 and finally X_5 alone."""
    up = DiscreteUpdater(fig33.pomdp)
    b = b_full(fig33)
    assert np.count_nonzero(b) == 24 and b.max() == pytest.approx(1 / 24)
    assert b[fig33.terminal] == 0.0
    sizes = []
    for z in ["up", "right", "down", "right"]:
        b = up.update(b, "wait", z)
        sizes.append(np.count_nonzero(b))
    assert sizes == [7, 4, 2, 1]
    assert b[fig33.state("X", 5)] == pytest.approx(1.0)


def test_initial_beliefs_restricted_to_available_tasks(fig33):
    b = b_partial(fig33, 2, available={"X", "Z"})
    assert support(b, fig33.pomdp.states) == pytest.approx({"t1_X_2": 0.5, "t3_Z_2": 0.5})
    b = b_full(fig33, available=["Y"])
    assert np.count_nonzero(b) == 8  # Y's start state and its 7 action states
    assert all(name.startswith("t2_Y_") for name in support(b, fig33.pomdp.states))
    # a task the model does not hold is simply not a candidate
    assert np.array_equal(b_full(fig33, available=["Y", "Q"]), b)


def test_b_partial_leaves_out_trajectories_already_finished():
    m = HandBuiltAte({"P": ["left", "collect"], "Q": ["up", "up", "up", "collect"]})
    b = b_partial(m, 3)
    assert support(b, m.pomdp.states) == {"t2_Q_3": 1.0}
    with pytest.raises(BeliefError):
        b_partial(m, 5)
    with pytest.raises(BeliefError):
        b_partial(m, 0, available=[])


def test_figure_traces_hold_for_the_ate_builders_model():
    """The same X, Y, Z built by atepomdp.ate gives the same narrowing (figs 4.1 and 4.2)."""
    from atepomdp.ate import ate_model_from_trajectories
    from atepomdp.behaviours import Trajectory
    from atepomdp.gridworld import Move, step

    trajectories = []
    for task, labels in FIG_3_3.items():
        moves = tuple(Move.parse(label) for label in labels)
        cells = [(10, 10)]
        for move in moves[:-1]:
            cells.append(step(cells[-1], move, 21, 21))
        trajectories.append(Trajectory("P", task, moves, tuple(cells)))
    model = ate_model_from_trajectories(trajectories, "P", "D")
    assert len(model.pomdp.states) == 25
    up = DiscreteUpdater(model.pomdp)
    b = b_partial(model, 1)
    sizes = []
    for z in ["up", "right", "down"]:
        b = up.update(b, "wait", z)
        sizes.append(np.count_nonzero(b))
    assert sizes == [3, 2, 1] and b[model.state("X", 4)] == pytest.approx(1.0)
    b = b_full(model)
    sizes = [np.count_nonzero(b)]
    for z in ["up", "right", "down", "right"]:
        b = up.update(b, "wait", z)
        sizes.append(np.count_nonzero(b))
    assert sizes == [24, 7, 4, 2, 1] and b[model.state("X", 5)] == pytest.approx(1.0)


def test_moves_left_is_the_longest_way_any_held_state_still_has():
    """Counted on the figure's trajectories (7 moves each, the collect included): the
    robot that is certain of X knows when the person will have collected it."""
    from atepomdp.ate import ate_model_from_trajectories
    from atepomdp.behaviours import Trajectory
    from atepomdp.gridworld import Move, step

    lengths = {"X": 7, "Y": 3, "Z": 5}
    trajectories = []
    for task, labels in FIG_3_3.items():
        kept = labels[: lengths[task] - 1]
        moves = (*(Move.parse(label) for label in kept), Move.COLLECT)
        cells = [(10, 10)]
        for move in moves[:-1]:
            cells.append(step(cells[-1], move, 21, 21))
        trajectories.append(Trajectory("P", task, moves, tuple(cells)))
    model = ate_model_from_trajectories(trajectories, "P", "D")
    one = np.zeros(len(model.pomdp.states))
    one[model.state("X", 4)] = 1.0
    assert model.moves_left(one) == 3  # two moves and the collect
    spread = np.zeros_like(one)
    spread[[model.state("Y", 1), model.state("Z", 1), model.state("X", 6)]] = 1 / 3
    assert model.moves_left(spread) == 4  # Z's: 5 - 1
    done = np.zeros_like(one)
    done[model.terminal] = 1.0
    assert model.moves_left(done) == 0
