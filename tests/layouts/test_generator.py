"""The random-layout generator: the counts asked for, distinct cells, the same layout for
the same seed, and a file the parser reads back to the same layout."""

from __future__ import annotations

import itertools

import pytest

from atepomdp.errors import LayoutError
from atepomdp.layouts import load, names, parse
from atepomdp.layouts.generator import (
    OBJECT_LETTERS,
    layout_text,
    parse_size,
    random_layout,
)
from atepomdp.layouts.parser import format_layout

SHAPES = [(1, 2, 1, 1), (5, 5, 4, 1), (3, 7, 6, 2), (15, 15, 10, 3), (4, 4, 13, 3), (6, 9, 25, 1)]


@pytest.mark.parametrize(("rows", "cols", "objects", "starts"), SHAPES)
def test_counts_and_distinct_cells(rows, cols, objects, starts):
    for seed in range(5):
        layout = random_layout(rows, cols, objects, starts, seed=seed)
        assert (layout.n_rows, layout.n_cols) == (rows, cols)
        assert len(layout.objects) == objects
        assert len(layout.starts) == starts
        cells = list(layout.objects.values()) + list(layout.starts)
        assert len(set(cells)) == len(cells)  # no two things share a cell
        assert all(0 <= r < rows and 0 <= c < cols for r, c in cells)
        assert "H" not in layout.objects
        assert list(layout.objects) == sorted(layout.objects)


def test_a_full_grid_uses_every_cell():
    layout = random_layout(3, 4, 10, 2, seed=7)
    cells = set(layout.objects.values()) | set(layout.starts)
    assert cells == {(r, c) for r in range(3) for c in range(4)}


def test_same_seed_same_bytes_other_seeds_other_layouts():
    texts = [layout_text(random_layout(7, 7, 5, 1, seed=s)) for s in range(20)]
    assert texts[3] == layout_text(random_layout(7, 7, 5, 1, seed=3))
    grids = {tuple(parse(t).grid_lines()) for t in texts}
    assert len(grids) > 15  # C(49, 6) placements: twenty seeds should hardly ever meet


def test_seeds_spread_objects_over_the_grid():
    # every cell of a 4x4 grid holds an object for some seed (not a fixed corner pattern)
    used = set()
    for seed in range(200):
        used |= set(random_layout(4, 4, 2, 1, seed=seed).objects.values())
    assert used == set(itertools.product(range(4), range(4)))


@pytest.mark.parametrize(("rows", "cols", "objects", "starts"), SHAPES)
def test_file_round_trip(rows, cols, objects, starts):
    layout = random_layout(rows, cols, objects, starts, seed=11)
    text = layout_text(layout)
    assert parse(text, source=layout.name) == layout
    assert layout.perspectives()[:starts] == layout.start_names


def test_format_layout_round_trips_the_shipped_layouts():
    for name in names():
        layout = load(name)
        assert parse(format_layout(layout), source=layout.source) == layout


def test_object_letters_skip_the_start_letter():
    assert len(OBJECT_LETTERS) == 25 and "H" not in OBJECT_LETTERS
    assert OBJECT_LETTERS[:8] == ("A", "B", "C", "D", "E", "F", "G", "I")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((2, 2, 4, 1), "do not fit on a 2x2 grid"),
        ((5, 5, 0, 1), "objects must be between 1 and 25"),
        ((9, 9, 26, 1), "objects must be between 1 and 25"),
        ((5, 5, 3, 0), "start cells must be at least 1"),
        ((0, 5, 3, 1), "rows must be between 1 and 100"),
        ((5, 101, 3, 1), "columns must be between 1 and 100"),
    ],
)
def test_impossible_requests_are_refused(args, message):
    with pytest.raises(LayoutError, match=message):
        random_layout(*args)


def test_parse_size():
    assert parse_size("7x9") == (7, 9)
    assert parse_size(" 15X15 ") == (15, 15)
    for bad in ("7", "7x", "x7", "7x7x7", "-1x3", "axb"):
        with pytest.raises(LayoutError, match="expected ROWSxCOLUMNS"):
            parse_size(bad)
