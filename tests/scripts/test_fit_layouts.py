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
        # H one row up: A is now next to it, and C two moves away
        ("..A../D.H.B/...../..C../.....", False, "A is nearer the start than C"),
        # H one row up, C one row up: A and C both next to H
        ("..A../D.H.B/..C../...../.....", False, "A is as near the start as C"),
    ],
)
def test_5x5b_prose_needs_c_nearest_the_start_and_a_first_move_per_object(
    grid: str, kept: bool, why: str
) -> None:
    assert fit.keeps_prose(fit.Placement.from_grid(grid.split("/")), "5x5b") is kept, why
