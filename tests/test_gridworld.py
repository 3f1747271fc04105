"""The gridworld's moves: names, shifts, the edge rule and the distance."""

from __future__ import annotations

import pytest

from atepomdp.errors import MoveError
from atepomdp.gridworld import Move, manhattan, step


def test_move_values_are_the_contract() -> None:
    """The integers index arrays and files, so they are fixed."""
    assert [int(m) for m in (Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT, Move.COLLECT)] == [
        0,
        1,
        2,
        3,
        4,
    ]


@pytest.mark.parametrize("move", list(Move))
def test_label_round_trips(move: Move) -> None:
    """`Move.parse(move.label)` gives the move back; labels are lower case."""
    assert move.label == move.label.lower()
    assert Move.parse(move.label) is move
    assert Move.parse(move.label.upper()) is move


def test_parse_rejects_unknown_word() -> None:
    """An unknown move is a user error that lists the known moves."""
    with pytest.raises(MoveError, match=r"north.*up, down, left, right, collect"):
        Move.parse("north")


@pytest.mark.parametrize(
    ("move", "expected"),
    [
        (Move.UP, (1, 2)),
        (Move.DOWN, (3, 2)),
        (Move.LEFT, (2, 1)),
        (Move.RIGHT, (2, 3)),
        (Move.COLLECT, (2, 2)),
    ],
)
def test_step_inside(move: Move, expected: tuple[int, int]) -> None:
    """Row 0 is the top: `up` lowers the row, `left` lowers the column."""
    assert step((2, 2), move, 5, 5) == expected


@pytest.mark.parametrize(
    ("cell", "move"),
    [((0, 3), Move.UP), ((4, 3), Move.DOWN), ((2, 0), Move.LEFT), ((2, 6), Move.RIGHT)],
)
def test_walking_into_the_edge_stays_put(cell: tuple[int, int], move: Move) -> None:
    """A 5x7 grid: each edge holds the person in place."""
    assert step(cell, move, 5, 7) == cell


def test_manhattan() -> None:
    """|drow| + |dcol|, symmetric, zero on the same cell."""
    assert manhattan((0, 0), (4, 4)) == 8
    assert manhattan((3, 1), (0, 4)) == manhattan((0, 4), (3, 1)) == 6
    assert manhattan((2, 2), (2, 2)) == 0
