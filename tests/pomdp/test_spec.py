"""The keyword builder: tiger in every accepted form equals the hand-made one, rewards over
(s, a, s', z) fold like a .POMDP file's, and mistakes name the field and the entry."""

from __future__ import annotations

import numpy as np
import pytest

from atepomdp.errors import ModelError
from atepomdp.formats.pomdp_read import parse_pomdp
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.spec import from_spec

NAMES = {
    "states": ["tiger-left", "tiger-right"],
    "actions": ["listen", "open-left", "open-right"],
    "observations": ["tiger-left", "tiger-right"],
}
TIGER_O = {"listen": [[0.85, 0.15], [0.15, 0.85]], "*": "uniform"}


def _same(a, b) -> None:
    assert (a.states, a.actions, a.observations) == (b.states, b.actions, b.observations)
    for field in ("T", "O", "R", "start"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.discount == b.discount


def test_tiger_from_shorthands_by_action():
    built = from_spec(
        **NAMES,
        T={"listen": "identity", "*": "uniform"},
        O=TIGER_O,
        R={
            "listen": -1,
            "open-left": {"tiger-left": -100, "tiger-right": 10},
            "open-right": [10, -100],
        },
        discount=0.75,
    )
    _same(built, tiger())


def test_tiger_from_entries_like_a_data_frame():
    built = from_spec(
        **NAMES,
        T=[
            ("*", "*", "*", 0.5),
            ("listen", "*", "*", 0.0),
            ("listen", "tiger-left", "tiger-left", 1.0),
            ("listen", "tiger-right", "tiger-right", 1.0),
        ],
        O=[
            ("*", "*", "*", 0.5),
            ("listen", "tiger-left", "tiger-left", 0.85),
            ("listen", "tiger-left", "tiger-right", 0.15),
            ("listen", "tiger-right", "tiger-left", 0.15),
            ("listen", "tiger-right", "tiger-right", 0.85),
        ],
        R=[
            ("listen", "*", -1),
            ("open-left", "tiger-left", -100),
            ("open-left", "tiger-right", 10),
            ("open-right", "tiger-left", 10),
            ("open-right", "tiger-right", -100),
        ],
        discount=0.75,
        start="uniform",
    )
    _same(built, tiger())


def test_tiger_from_full_arrays_and_indices():
    m = tiger()
    built = from_spec(
        states=2,
        actions=3,
        observations=2,
        T=m.T.tolist(),
        O=m.O,
        R=m.R,
        discount=0.75,
        start={0: 0.5, 1: 0.5},
    )
    assert built.states == ["s0", "s1"] and built.actions == ["a0", "a1", "a2"]
    assert np.array_equal(built.T, m.T) and np.array_equal(built.R, m.R)


def test_rows_by_state_with_certain_moves_and_start_sets():
    built = from_spec(
        states=["a", "b", "c"],
        actions=["go"],
        observations=["x", "y"],
        T={"go": {"a": "b", "b": {"c": 1.0}, "*": "uniform"}},
        O={"go": {"*": "x", "c": [0.25, 0.75]}},
        R=[("go", "*", 1.0)],
        discount=0.9,
        start=["a", "c"],
    )
    assert np.array_equal(built.T[0], [[0, 1, 0], [0, 0, 1], [1 / 3, 1 / 3, 1 / 3]])
    assert np.array_equal(built.O[0], [[1, 0], [1, 0], [0.25, 0.75]])
    assert np.array_equal(built.start, [0.5, 0.0, 0.5])


def test_rewards_over_next_state_and_observation_fold_like_a_pomdp_file():
    text = """discount: 0.9
values: reward
states: a b
actions: go
observations: x y
T: go
0.3 0.7
0.6 0.4
O: go
0.2 0.8
0.5 0.5
R: go : * : * : * 1.0
R: go : a : b : y 10.0
R: go : b : a : x -4.0
"""
    built = from_spec(
        states=["a", "b"],
        actions=["go"],
        observations=["x", "y"],
        T={"go": [[0.3, 0.7], [0.6, 0.4]]},
        O={"go": [[0.2, 0.8], [0.5, 0.5]]},
        R=[("go", "*", "*", "*", 1.0), ("go", "a", "b", "y", 10.0), ("go", "b", "a", "x", -4.0)],
        discount=0.9,
    )
    assert np.allclose(built.R, parse_pomdp(text).R)
    # by hand: a pays 1 + 0.7 * 0.5 * (10 - 1); b pays 1 + 0.6 * 0.2 * (-4 - 1)
    assert np.allclose(built.R, [[1 + 0.35 * 9, 1 - 0.12 * 5]])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"T": {"listen": "identity", "lissen": "uniform"}}, r"T: no action named 'lissen'"),
        ({"T": {"listen": "identity"}}, r"T: nothing given for action 'open-left'"),
        ({"T": {"*": {"tiger-left": "uniform"}}}, r"T\['\*'\]: no row for state 'tiger-right'"),
        ({"T": {"*": "diagonal"}}, r"T\['\*'\]: 'diagonal' is not a shorthand"),
        ({"O": {"*": [[1, 0]]}}, r"O\['\*'\]: expected shape \(2, 2\)"),
        ({"O": {"*": {"*": "tiger-middle"}}}, r"no observation named 'tiger-middle'"),
        ({"T": {"*": [[0.5, 0.4], [0.5, 0.5]]}}, r"T row \(action, state\) \(listen, tiger-left\)"),
        ({"R": {"listen": {"tiger-left": -1}}}, r"R: no reward for action 'listen' in state"),
        ({"R": [("listen", "*", "much")]}, r"R entry 0 .*expected a number"),
        ({"start": "tiger-middle"}, r"start: no state named 'tiger-middle'"),
        ({"start": [0.7, 0.7]}, r"start sums to 1.4"),
        ({"discount": "high"}, r"discount: expected a number"),
    ],
)
def test_mistakes_name_the_field_and_the_entry(change, message):
    spec = {
        **NAMES,
        "T": {"listen": "identity", "*": "uniform"},
        "O": TIGER_O,
        "R": {"*": 0},
        "discount": 0.75,
    }
    spec.update(change)
    with pytest.raises(ModelError, match=message):
        from_spec(**spec)


def test_identity_observations_need_as_many_observations_as_states():
    with pytest.raises(ModelError, match=r"O\['go'\]: 'identity' needs as many observations"):
        from_spec(
            states=2,
            actions=["go"],
            observations=3,
            T={"go": "identity"},
            O={"go": "identity"},
            R={"go": 0},
            discount=0.5,
        )
