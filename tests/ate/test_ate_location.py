"""Location observations (the dissertation's Appendix B): each observation is the pair
(move, cell the person then stands in). Checked on hand-worked trajectories, against the
pairs walked here with `gridworld.step` on every layout, on Two-Starts' identical-move
trajectories, and through the file (the `build` command's are checked in
cli/test_cli_build.py)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import shipped_behaviours as behaviours

from atepomdp import layouts
from atepomdp.ate import ate_model_from_trajectories, build_ate_model, build_full_ate_model
from atepomdp.ate.beliefs import b_partial
from atepomdp.behaviours import Trajectory
from atepomdp.formats import format_pomdp, parse_pomdp
from atepomdp.gridworld import Move, step
from atepomdp.pomdp.belief import DiscreteUpdater

U, D, L, R_, C = Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT, Move.COLLECT


def emitted(model, state: int) -> str:
    """The observation every action emits on arriving in ``state`` (checked to agree)."""
    p = model.pomdp
    names = {p.observations[int(np.argmax(p.O[a, state]))] for a in range(p.n_actions)}
    assert len(names) == 1
    return names.pop()


def test_hand_made_trajectories() -> None:
    """X: right, down, collect from (0, 0); Y: right, right, collect. Observations sorted
    by move (up, down, left, right, collect) then cell; `right_r0c1` is shared."""
    x = Trajectory("P", "X", (R_, D, C), ((0, 0), (0, 1), (1, 1)))
    y = Trajectory("P", "Y", (R_, R_, C), ((0, 0), (0, 1), (0, 2)))
    m = ate_model_from_trajectories([y, x], "P", location_observations=True)
    assert m.pomdp.observations == [
        "down_r1c1",
        "right_r0c1",
        "right_r0c2",
        "collect_r0c2",
        "collect_r1c1",
        "none",
    ]
    assert [emitted(m, m.state("X", k)) for k in range(4)] == [
        "none",
        "right_r0c1",
        "down_r1c1",
        "collect_r1c1",
    ]
    assert [emitted(m, m.state("Y", k)) for k in range(4)] == [
        "none",
        "right_r0c1",
        "right_r0c2",
        "collect_r0c2",
    ]
    assert emitted(m, m.terminal) == "none"
    assert m.manifest()["location_observations"] is True
    assert any("left_r2c1" in line for line in m.pomdp.header)


def test_sample_h_to_a_by_hand() -> None:
    """Sample, H at (2, 2) to A at (0, 0): left, left, up, up, collect, arriving in (2, 1),
    (2, 0), (1, 0), (0, 0), (0, 0)."""
    m = build_ate_model(behaviours("sample"), "H", location_observations=True)
    assert m.trajectories[0].moves == (L, L, U, U, C)
    assert [emitted(m, m.state("A", k)) for k in range(6)] == [
        "none",
        "left_r2c1",
        "left_r2c0",
        "up_r1c0",
        "up_r0c0",
        "collect_r0c0",
    ]
    plain = build_ate_model(behaviours("sample"), "H")
    np.testing.assert_array_equal(m.pomdp.T, plain.pomdp.T)
    np.testing.assert_array_equal(m.pomdp.R, plain.pomdp.R)
    assert m.pomdp.states == plain.pomdp.states


def walked_pairs(layout: layouts.Layout, trajectories: list[Trajectory]) -> set[tuple]:
    """(move, cell after it) of every move, walking from the perspective's cell."""
    pairs = set()
    for t in trajectories:
        here = layout.cell_of(t.perspective)
        for move in t.moves:
            if move != C:
                here = step(here, move, layout.n_rows, layout.n_cols)
            pairs.add((move.label, here))
        assert here == layout.cell_of(t.task)  # the walk ends on the object
    return pairs


@pytest.mark.parametrize("name", layouts.names())
def test_observations_are_the_walked_pairs_on_every_layout(name: str) -> None:
    """|Z| = distinct (move, cell) pairs + `none` ≤ |moves| · |cells| + 1, per perspective
    and for the full model; each observation names its pair."""
    layout = layouts.load(name)
    b = behaviours(name)
    models = [build_ate_model(b, p, location_observations=True) for p in layout.perspectives()]
    models.append(build_full_ate_model(b, location_observations=True))
    for m in models:
        pairs = walked_pairs(layout, list(m.trajectories))
        names = {f"{move}_r{r}c{c}" for move, (r, c) in pairs}
        assert set(m.pomdp.observations) == names | {"none"}
        assert m.pomdp.n_observations <= len(Move) * layout.n_rows * layout.n_cols + 1
        m.pomdp.validate()


def test_two_starts_identical_moves_become_distinct() -> None:
    """H1 -> A and H2 -> C are both left, left, collect; with locations the first move
    already tells them apart, and after it only H1's trajectories starting `left` remain."""
    b = behaviours("two-starts")
    plain = build_full_ate_model(b, perspectives=["H1", "H2"])
    loc = build_full_ate_model(b, perspectives=["H1", "H2"], location_observations=True)
    assert plain.trajectory("H1", "A").moves == plain.trajectory("H2", "C").moves == (L, L, C)
    same = [
        emitted(plain, plain.state("A", k, "H1")) == emitted(plain, plain.state("C", k, "H2"))
        for k in range(4)
    ]
    assert same == [True, True, True, True]
    assert emitted(loc, loc.state("A", 1, "H1")) == "left_r0c1"
    assert emitted(loc, loc.state("C", 1, "H2")) == "left_r4c1"
    belief = DiscreteUpdater(loc.pomdp).update(b_partial(loc, 0), "wait", "left_r0c1")
    support = {loc.pomdp.states[i] for i in np.flatnonzero(belief)}
    starting_left = {
        f"tH1_{t.task}_1" for t in loc.trajectories if t.perspective == "H1" and t.moves[0] == L
    }
    assert support == starting_left and "tH1_A_1" in support


def test_round_trip_through_the_file() -> None:
    """The location model survives the file."""
    p = build_full_ate_model(behaviours("sample"), "S", location_observations=True).pomdp
    back = parse_pomdp(format_pomdp(p))
    assert back.observations == p.observations
    np.testing.assert_allclose(back.O, p.O, atol=1e-9)
