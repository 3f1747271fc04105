"""Random layouts: a seeded generator of gridworlds of any size, for studies beyond the
shipped six.

`random_layout(n_rows, n_cols, objects, starts, seed)` places the start cells and the
objects on distinct cells: the cells are ranked by a keyed hash of (seed, size, cell), the
first ``starts`` become start cells and the next ``objects`` hold the objects, which are
lettered A, B, ... in reading order (skipping `H`, the start's letter). The ranking uses
SHA-256 alone, so a seed gives the same layout on every machine and library version, and
`format_layout` gives the same bytes. `layout_text` is the file a user can read and edit.
"""

from __future__ import annotations

import hashlib
import re

from atepomdp.errors import LayoutError
from atepomdp.gridworld import Cell
from atepomdp.layouts.parser import START, Layout, format_layout

#: the letters an object can have, in order (`H` marks a start cell)
OBJECT_LETTERS: tuple[str, ...] = tuple(
    chr(c) for c in range(ord("A"), ord("Z") + 1) if chr(c) != START
)
_SIZE_RE = re.compile(r"^\s*(\d+)\s*[xX×]\s*(\d+)\s*$")
MAX_SIDE = 100  # a guard: a person's walk and the models grow with the side


def parse_size(text: str) -> tuple[int, int]:
    """``"7x9"`` as (7 rows, 9 columns); LayoutError for anything else."""
    match = _SIZE_RE.match(text)
    if match is None:
        raise LayoutError(f"size {text!r}: expected ROWSxCOLUMNS, e.g. 7x7")
    return int(match.group(1)), int(match.group(2))


def layout_name(n_rows: int, n_cols: int, objects: int, starts: int, seed: int) -> str:
    """The name a random layout is given: `random-7x7-k5-s1-seed3`."""
    return f"random-{n_rows}x{n_cols}-k{objects}-s{starts}-seed{seed}"


def _rank(seed: int, n_rows: int, n_cols: int, cell: Cell) -> bytes:
    """A cell's place in the seed's shuffle of the grid."""
    key = f"{seed}|{n_rows}x{n_cols}|{cell[0]},{cell[1]}"
    return hashlib.sha256(key.encode()).digest()


def random_layout(
    n_rows: int,
    n_cols: int,
    objects: int,
    starts: int = 1,
    seed: int = 0,
    name: str | None = None,
) -> Layout:
    """A gridworld with ``starts`` start cells and ``objects`` objects on distinct cells.

    Args:
        n_rows, n_cols: the grid's size (1 to `MAX_SIDE` each).
        objects: how many objects (1 to 25: A..Z without H).
        starts: how many start cells (at least 1).
        seed: the shuffle's seed (a non-negative integer); the same seed, size and counts
            give the same layout.
        name: the layout's name (default: `layout_name`).

    Returns:
        The layout, as the parser would give it for its `format_layout` text.
    """
    for what, value in (("rows", n_rows), ("columns", n_cols)):
        if not 1 <= value <= MAX_SIDE:
            raise LayoutError(f"{what} must be between 1 and {MAX_SIDE}, not {value}")
    if not 1 <= objects <= len(OBJECT_LETTERS):
        raise LayoutError(f"objects must be between 1 and {len(OBJECT_LETTERS)}, not {objects}")
    if starts < 1:
        raise LayoutError(f"start cells must be at least 1, not {starts}")
    if seed < 0:
        raise LayoutError(f"the seed must be non-negative, not {seed}")
    if objects + starts > n_rows * n_cols:
        raise LayoutError(
            f"{objects} objects and {starts} start cell(s) do not fit on a "
            f"{n_rows}x{n_cols} grid of {n_rows * n_cols} cells"
        )
    cells = [(r, c) for r in range(n_rows) for c in range(n_cols)]
    shuffled = sorted(cells, key=lambda cell: _rank(seed, n_rows, n_cols, cell))
    start_cells = tuple(sorted(shuffled[:starts]))  # reading order, as the parser lists them
    object_cells = sorted(shuffled[starts : starts + objects])
    name = name or layout_name(n_rows, n_cols, objects, starts, seed)
    return Layout(
        name=name,
        n_rows=n_rows,
        n_cols=n_cols,
        starts=start_cells,
        objects=dict(zip(OBJECT_LETTERS, object_cells, strict=False)),
        source=name,
        description=f"random {n_rows}x{n_cols}, {objects} objects, {starts} start(s), seed {seed}",
    )


def layout_text(layout: Layout) -> str:
    """A random layout's file: a comment saying how it was made, then `format_layout`."""
    return "# made by atepomdp random-layout\n" + format_layout(layout)
