"""The layout file format: the parser, and the `Layout` it gives.

A layout file is plain text a person can read and edit::

    # Sample gridworld: objects in the corners     <- `#` starts a comment (anywhere)
    name: sample                                    <- optional header line(s)
    A...B                                           <- the grid, one character per cell
    .....
    ..H..
    .....
    C...D
    trajectory H A: left left up up collect         <- optional explicit trajectories

Grid characters: `.` an empty cell, `H` a start cell of the person, `A`..`Z` (except
`H`) an object, each at most once. The grid is one block of equally long rows; blank
lines and comments may surround it. With one start cell its perspective is called `H`;
with several they are `H1`, `H2`, ... in reading order (left to right, top to bottom).

Header lines are `key: value` with the keys `name` (defaults to the file's stem; letters,
digits, `_` and `-` only, since it becomes part of file names, so a name can never lead a
write outside its folder) and `description`. A UTF-8 byte-order mark is skipped. A line
`trajectory P T: move move ... collect` states the person's own behaviour from
perspective `P` (a start, or an object's cell after collecting it) to object `T`; it
replaces the learned trajectory for that pair. Its moves are `up`, `down`, `left`,
`right`, `collect`; it must stay inside the grid, and end with `collect`
on `T`'s cell (and `collect` nowhere before). It need not be a shortest path. Errors are
`LayoutError`s located by file, line and column.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

from atepomdp.errors import LayoutError, MoveError
from atepomdp.gridworld import Cell, Move, in_grid

START = "H"
EMPTY = "."

_HEADER_KEYS = ("name", "description")
#: what a layout's name may hold: it becomes part of file and folder names
NAME_RE = re.compile(r"[A-Za-z0-9_-]+")
_HEADER_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_-]*)\s*:\s*(.*)$")
_TRAJECTORY_RE = re.compile(r"^trajectory\b")


@dataclass(frozen=True)
class Layout:
    """One gridworld: its size, the person's start cells, the objects and stated habits."""

    name: str
    n_rows: int
    n_cols: int
    starts: tuple[Cell, ...]
    objects: dict[str, Cell]  # ordered by name
    explicit: dict[tuple[str, str], tuple[Move, ...]] = field(default_factory=dict)
    source: str = "<string>"
    description: str = ""

    def __hash__(self) -> int:
        """Hash by content, so a layout can key the in-process memo of behaviours."""
        return hash(
            (
                self.name,
                self.n_rows,
                self.n_cols,
                self.starts,
                tuple(self.objects.items()),
                tuple(sorted(self.explicit.items())),
                self.source,
            )
        )

    @property
    def start_names(self) -> list[str]:
        """The start perspectives: `["H"]`, or `["H1", "H2", ...]` in reading order."""
        if len(self.starts) == 1:
            return [START]
        return [f"{START}{i}" for i in range(1, len(self.starts) + 1)]

    @property
    def tasks(self) -> list[str]:
        """The object names (one task per object), in name order."""
        return list(self.objects)

    def perspectives(self) -> list[str]:
        """Every place the person can stand when choosing a task: starts, then objects."""
        return self.start_names + self.tasks

    def is_start(self, perspective: str) -> bool:
        """Whether `perspective` names a start cell (rather than an object's cell)."""
        return perspective in self.start_names

    def cell_of(self, perspective: str) -> Cell:
        """The cell of a start perspective or of an object; `LayoutError` if unknown."""
        if perspective in self.objects:
            return self.objects[perspective]
        names = self.start_names
        if perspective in names:
            return self.starts[names.index(perspective)]
        known = ", ".join(self.perspectives())
        raise LayoutError(
            f"layout {self.name!r} has no perspective {perspective!r} (known: {known})"
        )

    def char_at(self, cell: Cell) -> str:
        """The grid character of `cell` as the layout file writes it."""
        for name, where in self.objects.items():
            if where == cell:
                return name
        return START if cell in self.starts else EMPTY

    def grid_lines(self) -> list[str]:
        """The grid as rows of characters, the way a layout file writes it."""
        return [
            "".join(self.char_at((r, c)) for c in range(self.n_cols)) for r in range(self.n_rows)
        ]


def parse(text: str, source: str = "<string>") -> Layout:
    """Parse a layout file's text; `source` names it in errors and in `Layout.source`.
    A UTF-8 byte-order mark at the start (which some editors write) is skipped."""
    return _Parser(text.removeprefix("\ufeff"), source).run()


class _Parser:
    """One pass over a layout file's lines; keeps where each thing came from for errors."""

    def __init__(self, text: str, source: str) -> None:
        self.text = text
        self.source = source
        self.header: dict[str, str] = {}
        self.grid: list[tuple[int, int, str]] = []  # (line number, column offset, row text)
        self.trajectories: list[tuple[int, int, str]] = []
        self.grid_closed = False

    def error(self, message: str, line: int | None = None, column: int | None = None) -> NoReturn:
        """Raise a `LayoutError` at `line`/`column` of this file."""
        raise LayoutError(message, file=self.source, line=line, column=column)

    def run(self) -> Layout:
        """Sort the lines into header, grid and trajectories, then build the layout."""
        for number, raw in enumerate(self.text.splitlines(), start=1):
            content = raw.split("#", 1)[0].rstrip()
            stripped = content.lstrip()
            offset = len(content) - len(stripped)
            if not stripped:
                if self.grid:
                    self.grid_closed = True
                continue
            if _TRAJECTORY_RE.match(stripped):
                self.trajectories.append((number, offset, stripped))
                self.grid_closed = bool(self.grid)
                continue
            header = _HEADER_RE.match(stripped)
            if header:
                self.read_header(number, offset, header)
                self.grid_closed = bool(self.grid)
                continue
            if self.grid_closed:
                self.error("the grid must be one block of rows (found a second block)", number)
            self.grid.append((number, offset, stripped))
        return self.build()

    def read_header(self, number: int, offset: int, match: re.Match[str]) -> None:
        """Record a `key: value` header line; unknown or repeated keys are errors."""
        key, value = match.group(1).lower(), match.group(2).strip()
        if key not in _HEADER_KEYS:
            known = ", ".join(_HEADER_KEYS)
            self.error(f"unknown header key {key!r} (known: {known})", number, offset + 1)
        if key in self.header:
            self.error(f"header key {key!r} given twice", number, offset + 1)
        if key == "name" and not value:
            self.error("empty layout name", number, offset + 1)
        if key == "name" and not NAME_RE.fullmatch(value):
            self.error(
                f"bad layout name {value!r}: use letters, digits, '_' and '-' only "
                "(the name becomes part of file names)",
                number,
                offset + match.start(2) + 1,
            )
        self.header[key] = value

    def build(self) -> Layout:
        """Check the grid, collect starts and objects, then read the trajectory lines."""
        if not self.grid:
            self.error("no grid in layout (expected rows of '.', 'H' and 'A'..'Z')")
        width = len(self.grid[0][2])
        starts: list[Cell] = []
        objects: dict[str, tuple[Cell, int, int]] = {}
        for row, (number, offset, line) in enumerate(self.grid):
            for col, char in enumerate(line):
                if col >= width:
                    self.error(
                        f"ragged rows: row {row + 1} has {len(line)} cells, "
                        f"the first row has {width}",
                        number,
                        offset + width + 1,
                    )
                if char == EMPTY:
                    continue
                if char == START:
                    starts.append((row, col))
                elif "A" <= char <= "Z":
                    if char in objects:
                        _, first_line, first_col = objects[char]
                        self.error(
                            f"duplicate object {char!r} (first at line {first_line}, "
                            f"column {first_col})",
                            number,
                            offset + col + 1,
                        )
                    objects[char] = ((row, col), number, offset + col + 1)
                else:
                    self.error(
                        f"unknown character {char!r} in grid (expected '.', 'H' or 'A'..'Z')",
                        number,
                        offset + col + 1,
                    )
            if len(line) < width:
                self.error(
                    f"ragged rows: row {row + 1} has {len(line)} cells, the first row has {width}",
                    number,
                    offset + len(line) + 1,
                )
        if not starts:
            self.error("no start cell 'H' in the grid", self.grid[0][0])
        if not objects:
            self.error("no objects 'A'..'Z' in the grid", self.grid[0][0])
        name = self.header.get("name") or _stem(self.source)
        if not NAME_RE.fullmatch(name):
            self.error(
                f"the file's name {name!r} is not a layout name (letters, digits, '_' and "
                "'-' only, as it becomes part of file names): give one with a 'name:' line",
                self.grid[0][0],
            )
        layout = Layout(
            name=name,
            n_rows=len(self.grid),
            n_cols=width,
            starts=tuple(starts),
            objects={k: objects[k][0] for k in sorted(objects)},
            source=self.source,
            description=self.header.get("description", ""),
        )
        explicit: dict[tuple[str, str], tuple[Move, ...]] = {}
        for number, offset, line in self.trajectories:
            key, moves = self.read_trajectory(layout, number, offset, line)
            if key in explicit:
                self.error(f"trajectory {key[0]} {key[1]} stated twice", number, offset + 1)
            explicit[key] = moves
        return Layout(
            name=layout.name,
            n_rows=layout.n_rows,
            n_cols=layout.n_cols,
            starts=layout.starts,
            objects=layout.objects,
            explicit=dict(sorted(explicit.items())),
            source=layout.source,
            description=layout.description,
        )

    def read_trajectory(
        self, layout: Layout, number: int, offset: int, line: str
    ) -> tuple[tuple[str, str], tuple[Move, ...]]:
        """Parse and check `trajectory P T: moves`: it must walk in the grid to T, collect."""
        tokens = _tokens(line, offset)
        colon = next((i for i, (_, word) in enumerate(tokens) if word == ":"), None)
        if colon is None or colon != 3:
            self.error(
                "a trajectory line reads 'trajectory PERSPECTIVE TASK: move ... collect'",
                number,
                offset + 1,
            )
        (p_col, perspective), (t_col, task) = tokens[1], tokens[2]
        if perspective not in layout.perspectives():
            known = ", ".join(layout.perspectives())
            self.error(f"unknown perspective {perspective!r} (known: {known})", number, p_col)
        if task not in layout.objects:
            known = ", ".join(layout.tasks)
            self.error(f"unknown task {task!r} (objects: {known})", number, t_col)
        if task == perspective:
            self.error(f"trajectory from {task} to itself", number, t_col)
        move_tokens = tokens[4:]
        if not move_tokens:
            self.error("trajectory has no moves", number, tokens[3][0])
        cell = layout.cell_of(perspective)
        moves: list[Move] = []
        for i, (col, word) in enumerate(move_tokens):
            try:
                move = Move.parse(word)
            except MoveError as exc:
                self.error(str(exc), number, col)
            last = i == len(move_tokens) - 1
            if move is Move.COLLECT and not last:
                self.error("'collect' may only end a trajectory", number, col)
            if move is not Move.COLLECT:
                target = (cell[0] + move.delta[0], cell[1] + move.delta[1])
                if not in_grid(target, layout.n_rows, layout.n_cols):
                    self.error(
                        f"move {word!r} walks off the grid from (row {cell[0]}, col {cell[1]})",
                        number,
                        col,
                    )
                cell = target
            moves.append(move)
        end_col = move_tokens[-1][0]
        if moves[-1] is not Move.COLLECT:
            self.error(f"trajectory to {task} must end with 'collect'", number, end_col)
        if cell != layout.objects[task]:
            goal = layout.objects[task]
            self.error(
                f"trajectory collects at (row {cell[0]}, col {cell[1]}), but {task} is at "
                f"(row {goal[0]}, col {goal[1]})",
                number,
                end_col,
            )
        return (perspective, task), tuple(moves)


def _tokens(line: str, offset: int) -> list[tuple[int, str]]:
    """Split a trajectory line into (1-based column, word) pairs, `:` its own word."""
    return [(offset + m.start() + 1, m.group(0)) for m in re.finditer(r":|[^\s:]+", line)]


def _stem(source: str) -> str:
    """A layout's default name: its file's stem (`my-kitchen` for `my-kitchen.txt`)."""
    return Path(source).stem if source and not source.startswith("<") else "unnamed"


def format_layout(layout: Layout) -> str:
    """A layout as the file text `parse` reads back to an equal layout: its header, grid
    and stated trajectories."""
    lines = []
    for key, value in (("name", layout.name), ("description", layout.description)):
        if "#" in value or "\n" in value:
            raise LayoutError(f"the layout's {key} {value!r} cannot hold '#' or a line break")
        if value:
            lines.append(f"{key}: {value}")
    lines += layout.grid_lines()
    for (perspective, task), moves in layout.explicit.items():
        words = " ".join(move.label for move in moves)
        lines.append(f"trajectory {perspective} {task}: {words}")
    return "\n".join(lines) + "\n"
