"""TabularPOMDP.validate: each kind of mistake is caught and named."""

from __future__ import annotations

import numpy as np
import pytest

from atepomdp.errors import ModelError
from atepomdp.pomdp.model import TabularPOMDP


def small() -> TabularPOMDP:
    """A valid two-state, two-action, two-observation model built by hand."""
    T = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.5, 0.5], [0.5, 0.5]]])
    O = np.array([[[0.9, 0.1], [0.2, 0.8]], [[0.5, 0.5], [0.5, 0.5]]])  # noqa: E741
    R = np.array([[-1.0, -1.0], [10.0, -10.0]])
    return TabularPOMDP(
        ["left", "right"], ["look", "go"], ["l", "r"], T, O, R, 0.9, np.array([0.5, 0.5])
    )


def test_a_proper_model_validates() -> None:
    """No problems, no exception; sizes and index look-ups work."""
    m = small()
    assert m.problems() == []
    m.validate()
    assert (m.n_states, m.n_actions, m.n_observations) == (2, 2, 2)
    assert m.state_index("right") == 1 and m.action_index("go") == 1
    assert m.R[1, 0] == 10.0  # R[a, s]
    with pytest.raises(ModelError, match="no state named 'up'"):
        m.state_index("up")


def mutated(**changes) -> TabularPOMDP:
    """small() with some fields replaced."""
    m = small()
    for key, value in changes.items():
        setattr(m, key, value)
    return m


def bad_T_row() -> TabularPOMDP:
    m = small()
    m.T[1, 1] = [0.5, 0.4]
    return m


def negative_O() -> TabularPOMDP:
    m = small()
    m.O[0, 0] = [1.2, -0.2]
    return m


@pytest.mark.parametrize(
    ("model", "words"),
    [
        (bad_T_row(), "T row (action, state) (go, right) sums to 0.900000"),
        (negative_O(), "O[look, left, r] = -0.2"),
        (mutated(T=np.ones((2, 2, 3)) / 3), "T has shape (2, 2, 3)"),
        (mutated(R=np.zeros((2,))), "R has shape (2,)"),
        (mutated(states=["left", "left"]), "state name 'left' appears twice"),
        (mutated(actions=["look", "1go"]), "'1go' is not a valid name"),
        (mutated(observations=["T", "r"]), "'T' is a reserved word"),
        (mutated(start=np.array([0.5, 0.4])), "start sums to 0.900000"),
        (mutated(start=np.array([1.5, -0.5])), "start[right] = -0.5"),
        (mutated(discount=1.5), "discount 1.5 is outside [0, 1]"),
        (mutated(discount=-0.1), "discount -0.1 is outside [0, 1]"),
        (mutated(states=[]), "no states"),
    ],
)
def test_each_problem_is_named(model: TabularPOMDP, words: str) -> None:
    """validate() raises ModelError whose message names the row, name or field at fault."""
    with pytest.raises(ModelError) as info:
        model.validate()
    found = model.problems()
    assert any(words in p for p in found)
    assert str(info.value).startswith(found[0])


def test_rows_within_the_originals_tolerance_are_fine() -> None:
    """A row 1e-6 off 1 passes (the original allows 1e-5); 1e-4 off does not."""
    m = small()
    m.O[0, 0] = [0.9 + 1e-6, 0.1]
    m.validate()
    m.O[0, 0] = [0.9 + 1e-4, 0.1]
    with pytest.raises(ModelError, match="O row"):
        m.validate()


def test_several_problems_are_counted() -> None:
    """The message says how many more problems there are."""
    m = mutated(discount=2.0, states=["a", "a"])
    with pytest.raises(ModelError, match=r"and 1 more problems"):
        m.validate()
