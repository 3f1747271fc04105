"""Pictures: the ASCII grid (rows, letters, arrows) and the PNGs (valid, sized, drawn)."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from atepomdp import layouts, render
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import RenderError
from atepomdp.layouts import load

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk, checking the signature first."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def colour_pixels(path: Path, hex_colour: str, tolerance: float = 0.06) -> int:
    """How many pixels of the PNG are within `tolerance` of a colour (per channel)."""
    import matplotlib.image

    image = matplotlib.image.imread(path)[..., :3]
    target = np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
    return int((np.abs(image - target) <= tolerance).all(axis=-1).sum())


@pytest.mark.parametrize("name", layouts.names())
def test_ascii_grid_has_the_layout_rows(name: str) -> None:
    """One text row per grid row, one character per cell, letters where the cells are."""
    layout = load(name)
    rows = render.ascii_grid(layout)
    assert len(rows) == layout.n_rows
    for r, row in enumerate(rows):
        cells = row.split(" ")
        assert len(cells) == layout.n_cols
        for c, ch in enumerate(cells):
            if (r, c) in layout.starts:
                assert ch == "H"
            elif (r, c) in layout.objects.values():
                assert layout.objects[ch] == (r, c)
            else:
                assert ch == "."


def test_ascii_arrows_of_sample_h_to_a() -> None:
    """H->A = left, left, up, up: arrows at (2,1), (2,0), (1,0); H and A stay letters."""
    layout = load("sample")
    rows = render.ascii_grid(layout, learn_behaviours(layout).of("H", "A"))
    assert rows == [
        "A . . . B",
        "^ . . . .",
        "^ < H . .",
        ". . . . .",
        "C . . . D",
    ]


def test_ascii_layout_numbers_rows_and_columns() -> None:
    """A header of column numbers, then each row prefixed by its number."""
    text = render.ascii_layout(load("7x7")).splitlines()
    assert len(text) == 8
    assert text[0].split() == [str(c) for c in range(7)]
    assert text[4].split()[0] == "3" and "H" in text[4]


def test_ascii_trajectories_side_by_side() -> None:
    """A title line then one line per grid row, one grid per trajectory."""
    layout = load("sample")
    trajectories = learn_behaviours(layout).from_perspective("A")
    lines = render.ascii_trajectories(trajectories, layout).splitlines()
    assert len(lines) == 1 + layout.n_rows
    assert lines[0].split() == ["->", "B", "(5)", "->", "C", "(5)", "->", "D", "(9)"]
    assert lines[1].count("A") == 3  # the top row, once per grid


@pytest.mark.parametrize("name", layouts.names())
def test_every_layout_renders_a_png(name: str, tmp_path: Path) -> None:
    """The start perspectives' PNG: valid, a sensible size, objects and arrows drawn."""
    layout = load(name)
    fig = render.behaviour_figure(learn_behaviours(layout), layout.start_names)
    path = render.save_png(fig, tmp_path / "f.png")
    width, height = png_size(path)
    assert 400 <= width <= 2000 and 400 <= height <= 2000
    assert colour_pixels(path, render.OBJECT_COLOUR) > 500
    assert colour_pixels(path, render.START_COLOUR) > 100
    assert colour_pixels(path, render.TRAJECTORY_COLOURS[0]) > 100
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]  # no temporary left behind


def test_all_perspectives_in_one_png(tmp_path: Path) -> None:
    """Sample's five perspectives (figures 3.2 and 3.7 together): a wide, tall picture."""
    fig = render.behaviour_figure(learn_behaviours(load("sample")))
    width, height = png_size(render.save_png(fig, tmp_path / "all.png"))
    assert 1000 <= width <= 4000 and 800 <= height <= 4000
    assert width > height  # three panels a row, two rows


def test_grid_only_png_has_no_trajectories(tmp_path: Path) -> None:
    """The plain gridworld (figures 3.1/4.3): cells and letters, no arrow colours."""
    path = render.save_png(render.figure([load("sample")]), tmp_path / "grid.png")
    width, height = png_size(path)
    assert 300 <= width <= 2000 and 300 <= height <= 2000
    assert colour_pixels(path, render.OBJECT_COLOUR) > 500
    for colour in render.TRAJECTORY_COLOURS:
        assert colour_pixels(path, colour) == 0


def test_several_layouts_side_by_side(tmp_path: Path) -> None:
    """Three layouts in a row (figure 4.5) make a wide picture."""
    fig = render.figure([load(n) for n in ("5x5a", "5x5b", "5x5c")], title="5x5")
    width, height = png_size(render.save_png(fig, tmp_path / "three.png"))
    assert width > 2 * height


def test_save_png_errors(tmp_path: Path) -> None:
    """A folder, or a file in a missing folder, is a RenderError naming the path."""
    fig = render.figure([load("sample")])
    with pytest.raises(RenderError, match="is a directory"):
        render.save_png(fig, tmp_path)
    with pytest.raises(RenderError, match="does not exist"):
        render.save_png(fig, tmp_path / "missing" / "f.png")
