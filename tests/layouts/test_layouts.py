"""The shipped layouts and the layout parser's checks and error locations."""

from __future__ import annotations

from pathlib import Path

import pytest

from atepomdp import layouts
from atepomdp.errors import LayoutError, LocatedError
from atepomdp.gridworld import Move
from atepomdp.layouts import Layout, load, parse

# The reconstructed layouts (docs/layouts.md), written out independently of the files.
GRIDS = {
    "sample": ["A...B", ".....", "..H..", ".....", "C...D"],
    "5x5a": ["....B", "....D", ".H...", "..A..", "...C."],
    "5x5b": [".C...", ".H.A.", "B....", ".....", ".D..."],
    "5x5c": ["H.B..", ".....", "....D", ".....", "..A.C"],
    "6x6": ["A....B", "......", ".C.E..", "...D..", "..H...", "......"],
    "7x7": [".A.B...", ".......", ".......", "...H.C.", ".......", ".F.....", "DE....."],
    "two-starts": ["A.H.B", ".....", ".....", ".....", "C.H.D"],
}


def test_registry_lists_the_seven_layouts() -> None:
    """`names()` gives exactly these layouts, sample first."""
    assert sorted(layouts.names()) == sorted(GRIDS)
    assert layouts.names()[0] == "sample"


@pytest.mark.parametrize("name", sorted(GRIDS))
def test_shipped_layout_has_its_grid(name: str) -> None:
    """Each file holds its grid above; objects and starts are where the grid says."""
    layout = load(name)
    grid = GRIDS[name]
    assert layout.name == name
    assert (layout.n_rows, layout.n_cols) == (len(grid), len(grid[0]))
    assert layout.grid_lines() == grid
    for r, row in enumerate(grid):
        for c, ch in enumerate(row):
            if ch == "H":
                assert (r, c) in layout.starts
            elif ch != ".":
                assert layout.objects[ch] == (r, c)
    assert list(layout.objects) == sorted(layout.objects)
    assert layout.explicit == {}


def test_sample_perspectives_and_cells() -> None:
    """One start is called `H`; perspectives list it before the objects."""
    layout = load("sample")
    assert layout.perspectives() == ["H", "A", "B", "C", "D"]
    assert layout.cell_of("H") == (2, 2)
    assert layout.cell_of("D") == (4, 4)


def test_two_starts_are_numbered_in_reading_order() -> None:
    """Several starts become H1, H2, ... left to right, top to bottom."""
    layout = load("two-starts")
    assert layout.perspectives()[:2] == ["H1", "H2"]
    assert layout.cell_of("H1") == (0, 2)
    assert layout.cell_of("H2") == (4, 2)


def test_unknown_perspective() -> None:
    """Asking for a perspective that is not there names the known ones."""
    with pytest.raises(LayoutError, match=r"no perspective 'Q'.*H, A, B, C, D"):
        load("sample").cell_of("Q")


def test_layout_is_hashable_by_content() -> None:
    """Two loads of one file are equal and hash alike (the behaviour memo relies on it)."""
    assert load("7x7") == load("7x7")
    assert hash(load("7x7")) == hash(load("7x7"))
    assert load("7x7") != load("6x6")


def test_load_user_file(tmp_path: Path) -> None:
    """A path loads as a user's layout; its name defaults to the file's stem."""
    path = tmp_path / "kitchen.txt"
    path.write_text("# a corridor\nA.H.B\n")
    layout = load(path)
    assert isinstance(layout, Layout)
    assert layout.name == "kitchen"
    assert layout.source == str(path)
    assert layout.objects == {"A": (0, 0), "B": (0, 4)}
    assert load(str(path)) == layout


def test_header_name_and_comments() -> None:
    """`name:` sets the name; comments and surrounding blank lines are ignored."""
    layout = parse("\n# hello\nname: demo  # trailing comment\n\nA.H  # row\n...\n\n")
    assert layout.name == "demo"
    assert (layout.n_rows, layout.n_cols) == (2, 3)
    assert layout.starts == ((0, 2),)


def test_unknown_layout_lists_known_names() -> None:
    """A name that is neither shipped nor a file: the error lists the shipped ones."""
    with pytest.raises(LayoutError) as info:
        load("no-such-layout")
    message = str(info.value)
    assert "no-such-layout" in message
    for name in GRIDS:
        assert name in message


def _error(text: str) -> LayoutError:
    """The error parsing `text` raises (as file `f.txt`)."""
    with pytest.raises(LayoutError) as info:
        parse(text, source="f.txt")
    assert isinstance(info.value, LocatedError)
    return info.value


@pytest.mark.parametrize(
    ("text", "line", "column", "words"),
    [
        ("A.H\n.x.\n", 2, 2, "unknown character 'x'"),
        ("name: t\n\n  A.H\n  .?.\n", 4, 4, "unknown character '?'"),
        ("A..\n...\n", 1, None, "no start cell"),
        ("A.H\n..A\n", 2, 3, "duplicate object 'A' (first at line 1, column 1)"),
        ("A.H\n..\n", 2, 3, "ragged rows"),
        ("A.H\n....\n", 2, 4, "ragged rows"),
        ("A.H\n\n...\n", 3, None, "one block"),
        ("A.H\ntrajectory H A: left left collect\n...\n", 3, None, "one block"),
        ("colour: red\nA.H\n", 1, 1, "unknown header key 'colour'"),
        ("...\n.H.\n", 1, None, "no objects"),
    ],
)
def test_grid_errors_are_located(text: str, line: int, column: int | None, words: str) -> None:
    """Each grid mistake names the file, the line and (where it applies) the column."""
    err = _error(text)
    assert err.file == "f.txt"
    assert err.line == line
    assert err.column == column
    assert words in err.message
    prefix = f"f.txt:{line}:{column}:" if column else f"f.txt:{line}:"
    assert str(err).startswith(prefix)


def test_empty_file() -> None:
    """No grid at all is an error naming the file."""
    err = _error("# nothing here\n")
    assert err.file == "f.txt"
    assert "no grid" in err.message


GRID = "A...B\n.....\n..H..\n.....\nC...D\n"


def test_explicit_trajectory_is_read() -> None:
    """A stated trajectory becomes `explicit[(perspective, task)]`."""
    layout = parse(GRID + "trajectory H A: up up left left collect\n")
    assert layout.explicit == {("H", "A"): (Move.UP, Move.UP, Move.LEFT, Move.LEFT, Move.COLLECT)}


def test_explicit_trajectory_may_detour() -> None:
    """A person's habit need not be a shortest path, only reach the object."""
    layout = parse(GRID + "trajectory A B: down right right right right up collect\n")
    assert len(layout.explicit[("A", "B")]) == 7


@pytest.mark.parametrize(
    ("line", "column", "words"),
    [
        ("trajectory H A: left left north up collect", 27, "unknown move 'north'"),
        ("trajectory H A: left left up up", 30, "must end with 'collect'"),
        ("trajectory H A: left up up collect", 28, "collects at (row 0, col 1)"),
        ("trajectory H A: left collect left up up collect", 22, "'collect' may only end"),
        ("trajectory H A: up up up left left collect", 23, "walks off the grid"),
        ("trajectory Q A: left collect", 12, "unknown perspective 'Q'"),
        ("trajectory H Z: left collect", 14, "unknown task 'Z'"),
        ("trajectory A A: collect", 14, "to itself"),
        ("trajectory H A left left up up collect", 1, "trajectory PERSPECTIVE TASK:"),
        ("trajectory H A:", 15, "no moves"),
    ],
)
def test_bad_trajectory_lines_are_located(line: str, column: int, words: str) -> None:
    """Trajectory mistakes point at the offending word on line 6."""
    err = _error(GRID + line + "\n")
    assert (err.line, err.column) == (6, column)
    assert words in err.message


def test_trajectory_stated_twice() -> None:
    """The same pair twice is an error at the second line."""
    err = _error(GRID + "trajectory H A: left left up up collect\n" * 2)
    assert err.line == 7
    assert "twice" in err.message


def test_unreadable_path(tmp_path: Path) -> None:
    """A directory is not a layout file: a LayoutError naming it."""
    with pytest.raises(LayoutError, match="not a layout file"):
        load(tmp_path)
