"""The person's gridworld: cells, the five moves, and what a move does.

A grid has `n_rows` x `n_cols` cells addressed `(row, col)`, row 0 at the top. The moves
`up`, `down`, `left`, `right` shift the person by one cell; walking into the edge leaves
them where they are; `collect` picks up the object in the current cell and stays put.
"""

from __future__ import annotations

from enum import IntEnum

from atepomdp.errors import MoveError

Cell = tuple[int, int]  # (row, col), row 0 at the top


class Move(IntEnum):
    """The person's actions; the integer values are fixed (they index arrays and files)."""

    UP = 0
    DOWN = 1
    LEFT = 2
    RIGHT = 3
    COLLECT = 4

    @property
    def label(self) -> str:
        """The lower-case name used in layout files, `.POMDP` files and printouts."""
        return self.name.lower()

    @property
    def delta(self) -> Cell:
        """The (row, col) shift of this move; `(0, 0)` for `collect`."""
        return _DELTAS[self]

    @property
    def arrow(self) -> str:
        """A one-character picture of the move (arrows, and a cross for `collect`)."""
        return _ARROWS[self]

    @classmethod
    def parse(cls, word: str) -> Move:
        """The move named `word` (`"left"`, case-insensitive); `MoveError` if none is."""
        try:
            return cls[word.strip().upper()]
        except KeyError:
            known = ", ".join(m.label for m in cls)
            raise MoveError(f"unknown move {word!r} (known: {known})") from None


_DELTAS: dict[Move, Cell] = {
    Move.UP: (-1, 0),
    Move.DOWN: (1, 0),
    Move.LEFT: (0, -1),
    Move.RIGHT: (0, 1),
    Move.COLLECT: (0, 0),
}

_ARROWS: dict[Move, str] = {
    Move.UP: "↑",
    Move.DOWN: "↓",
    Move.LEFT: "←",
    Move.RIGHT: "→",
    Move.COLLECT: "×",
}


def in_grid(cell: Cell, n_rows: int, n_cols: int) -> bool:
    """Whether `cell` lies inside an `n_rows` x `n_cols` grid."""
    return 0 <= cell[0] < n_rows and 0 <= cell[1] < n_cols


def step(cell: Cell, move: Move, n_rows: int, n_cols: int) -> Cell:
    """Where `move` from `cell` takes the person; walking into the edge stays put."""
    dr, dc = _DELTAS[move]
    target = (cell[0] + dr, cell[1] + dc)
    return target if in_grid(target, n_rows, n_cols) else cell


def manhattan(a: Cell, b: Cell) -> int:
    """The number of moves between two cells in an open grid (|drow| + |dcol|)."""
    return abs(a[0] - b[0]) + abs(a[1] - b[1])
