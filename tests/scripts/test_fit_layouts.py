"""The layout fit's reading of the text's prose: the shipped layouts keep it, and a
placement that breaks one of its conditions (checked by hand on the grid) does not."""

from __future__ import annotations

import pytest
from helpers import load_script

from atepomdp import layouts

fit = load_script("fit_layouts")


@pytest.mark.parametrize("name", sorted(fit.PROSE))
def test_every_shipped_layout_keeps_its_prose(name: str) -> None:
    assert fit.keeps_prose(fit.Placement.of(layouts.load(name)), name)


@pytest.mark.parametrize(
    ("grid", "kept", "why"),
    [
        # H in the centre; A above, B right, C below (next to H), D left: four first moves
        ("..A../...../D.H.B/..C../.....", True, "one cardinal direction per object"),
        # D moved to the lower left: horizontal first, it still starts with `left`
        ("..A../...../..H.B/..C../D....", True, "D's first move is still its own"),
        # A moved to the upper right: A and B both start with `right`
        ("....A/...../D.H.B/..C../.....", False, "A and B share their first move"),
        # H one row up: C, still straight below, is now three moves away
        ("..A../D.H.B/...../...../..C..", False, "C is not close to the start"),
    ],
)
def test_5x5b_prose_needs_c_near_the_start_and_a_first_move_per_object(
    grid: str, kept: bool, why: str
) -> None:
    assert fit.keeps_prose(fit.Placement.from_grid(grid.split("/")), "5x5b") is kept, why
