"""The shipped bounds on the robot teams' cells over the placements the None and Human
rows allow, and what the report says of them.

The bounds file is written by a long run of scripts/bound_teams.py. These tests check
that it is what today's code gives: the shipped layouts' cells and the placements at
each end of a range, simulated again, give the file's numbers exactly (same episodes,
same seeds), and those placements fit the None rows by a brute force over every task
order.
"""

from __future__ import annotations

import itertools
import math

import pandas as pd
import pytest

from atepomdp import layouts
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.gridworld import manhattan
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.departures import (
    DEPARTURES,
    departures_in_sum,
    load_placement_bounds,
    placement_bounds,
)
from atepomdp.report.fidelity import fidelity_cells
from atepomdp.simulation import simulate

#: the episodes and seed the shipped file was run with (its header says so)
EPISODES, SEED = 20, 0


def team_means(
    layout: layouts.Layout, team: str = "distance", belief: str = ""
) -> dict[tuple[str, str], float]:
    """One team's cells on one layout, by (order, metric), as a reproduction seeds its
    episodes and the fidelity section computes its cells (ATE models by the grid
    method)."""
    frames = [
        simulate(
            layout,
            team=team,
            belief=belief or None,
            order=order,
            episodes=EPISODES,
            seed=configuration_seed(SEED, Configuration(layout.name, order, team)),
            method="grid",
        )
        for order in (("random",) if team == "ate-s" else ("random", "arranged"))
    ]
    cells = fidelity_cells(pd.concat(frames, ignore_index=True), load_dissertation_tables())
    cells = cells[cells["team"] == team]
    return {(r.order, r.metric): float(r.ours) for r in cells.itertuples(index=False)}


def from_text(text: str, name: str) -> layouts.Layout:
    """A placement's one-line grid (rows joined by `/`) as a layout named ``name``."""
    return layouts.parse(f"name: {name}\n" + text.replace("/", "\n") + "\n", source=name)


def none_rows(layout: layouts.Layout) -> tuple[float, float]:
    """The None team's exact mean and σ of the total time over every task order: one
    step to think, the walk and one step to collect each task."""
    objects = list(layout.objects.values())
    totals = []
    for order in itertools.permutations(objects):
        walk, here = 0, layout.starts[0]
        for cell in order:
            walk += manhattan(here, cell)
            here = cell
        totals.append(2 * len(objects) + walk)
    mean = sum(totals) / len(totals)
    return mean, math.sqrt(sum((t - mean) ** 2 for t in totals) / len(totals))


def test_the_file_has_every_robot_cell_off_sample() -> None:
    bounds = load_placement_bounds()
    keys = set(
        zip(
            bounds["layout"],
            bounds["order"],
            bounds["team"],
            bounds["belief"],
            bounds["metric"],
            strict=True,
        )
    )
    for name in ("5x5a", "5x5b", "5x5c", "6x6", "7x7"):
        for order in ("random", "arranged"):
            groups = [("distance", ""), ("ate-d", "partial"), ("ate-d", "full")]
            if order == "random":
                groups += [("ate-s", "partial"), ("ate-s", "full")]
            for team, belief in groups:
                for metric in ("thinking", "total_time", "collisions"):
                    assert (name, order, team, belief, metric) in keys
    assert (bounds["low"] <= bounds["high"]).all()
    assert (bounds["within"] <= bounds["placements"]).all()
    assert (bounds["team_within"] <= bounds["placements"]).all()


@pytest.mark.parametrize("name", ["5x5a", "5x5b", "5x5c", "6x6"])
def test_the_shipped_layouts_distance_cells_are_todays(name: str) -> None:
    bounds = load_placement_bounds()
    ours = team_means(layouts.load(name))
    for row in bounds[(bounds["layout"] == name) & (bounds["team"] == "distance")].itertuples():
        assert ours[(row.order, row.metric)] == pytest.approx(row.shipped, abs=1e-4), row


@pytest.mark.parametrize("team", ["ate-d", "ate-s"])
def test_the_shipped_layouts_ate_cells_are_todays(team: str) -> None:
    bounds = load_placement_bounds()
    ours = team_means(layouts.load("5x5b"), team, "partial")
    mine = bounds[
        (bounds["layout"] == "5x5b") & (bounds["team"] == team) & (bounds["belief"] == "partial")
    ]
    assert len(mine) > 0
    for row in mine.itertuples():
        assert ours[(row.order, row.metric)] == pytest.approx(row.shipped, abs=1e-4), row


def test_the_ends_of_two_ranges_are_todays_and_fit_the_none_rows() -> None:
    bounds = load_placement_bounds()
    tables = load_dissertation_tables()
    chosen = bounds[
        (bounds["layout"] == "5x5a")
        & (bounds["team"] == "distance")
        & (bounds["metric"].isin(["thinking", "collisions"]))
    ]
    assert len(chosen) == 4
    for row in chosen.itertuples(index=False):
        for text, expected in ((row.low_placement, row.low), (row.high_placement, row.high)):
            layout = from_text(text, row.layout)
            assert team_means(layout)[(row.order, row.metric)] == pytest.approx(expected, abs=1e-4)
            mean, sd = none_rows(layout)
            for order in ("random", "arranged"):
                theirs = tables[
                    (tables["layout"] == row.layout)
                    & (tables["order"] == order)
                    & (tables["team"] == "none")
                    & (tables["metric"] == "total_time")
                ].set_index("statistic")["value"]
                # the mean within 2 SE of theirs, the σ within 2 SE of a sample σ of ours
                assert abs(mean - theirs["mean"]) <= 2 * theirs["sd"] / math.sqrt(20) + 1e-9
                assert abs(sd - theirs["sd"]) <= 2 * sd / math.sqrt(40) + 1e-9


def _cells(*rows: tuple[str, str, str, str, float]) -> pd.DataFrame:
    """Departing Distance cells: (table, layout, order, metric, the dissertation's)."""
    return pd.DataFrame(
        [
            dict(table=t, layout=lay, order=o, team="distance", belief="", metric=m, theirs=v)
            for t, lay, o, m, v in rows
        ]
    )


def _bounds(*rows: tuple[str, str, str, float, float, int]) -> pd.DataFrame:
    """Bounds of Distance cells: (layout, order, metric, low, high, placements within)."""
    return pd.DataFrame(
        [
            dict(
                layout=lay,
                order=o,
                team="distance",
                belief="",
                metric=m,
                low=lo,
                high=hi,
                within=w,
                placements=200,
            )
            for lay, o, m, lo, hi, w in rows
        ]
    )


def test_the_report_tells_ruled_out_cells_from_open_ones() -> None:
    bounds = _bounds(
        ("5x5a", "arranged", "collisions", 0.0, 0.1, 0),
        ("5x5b", "random", "thinking", 2.0, 4.0, 7),
    )
    text = placement_bounds(
        _cells(
            ("4.6", "5x5a", "arranged", "collisions", 1.3),
            ("4.4", "5x5b", "random", "thinking", 3.3),
            ("4.8", "5x5c", "arranged", "collisions", 1.9),  # not in the bounds: left out
            ("4.2", "sample", "arranged", "collisions", 0.5),  # Sample: no draw, said so
        ),
        bounds,
    )
    assert "1 of these cells stays outside 2 SE on every placement" in text
    assert "4.6 Distance collisions 0.00–0.10 against 1.30" in text
    assert "The other 1 come within 2 SE on some placements" in text
    assert "4.4 Distance thinking on 7 of 200" in text
    assert "4.8" not in text
    assert "The 1 Sample cell here had no draw: that layout is known." in text
    assert "Run on 200 placements per layout" in text
    assert placement_bounds(_cells(("4.8", "5x5c", "arranged", "collisions", 1.9)), bounds) == ""


def test_the_sum_counts_each_departing_cell_once_by_what_the_draws_show() -> None:
    bounds = _bounds(
        ("5x5a", "arranged", "collisions", 0.0, 0.1, 0),  # ruled out, by every reading too
        ("5x5b", "arranged", "thinking", 4.0, 5.0, 0),  # ruled out, not by every reading
        ("5x5c", "arranged", "total_time", 12.0, 19.0, 13),  # some placements bring it in
    )
    cells = _cells(
        ("4.6", "5x5a", "arranged", "collisions", 1.3),
        ("4.7", "5x5b", "arranged", "thinking", 6.95),
        ("4.8", "5x5c", "arranged", "total_time", 20.25),
        ("4.2", "sample", "arranged", "thinking", 6.6),  # Sample's: in no group, no draw
        ("4.6", "5x5a", "arranged", "total_time", 16.45),  # within 2 SE: not a departure
    )
    cells["z"] = [-6.0, -3.0, -2.5, -2.1, 1.0]
    arranged = next(d for d in DEPARTURES if d.key == "distance-arranged")
    groups = [(arranged, cells.iloc[:3])]
    placed_cells = pd.DataFrame(
        [
            dict(order="arranged", table="4.6", metric="collisions", within=0),
            dict(order="arranged", table="4.7", metric="thinking", within=3),
        ]
    )
    rest = cells.iloc[3:4]  # Sample's departing cell belongs to no group
    lines = departures_in_sum(cells, groups, rest, bounds, placed_cells)
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    assert rows[arranged.title] == f"| {arranged.title} | 3 | 2 | 1 | 1 | 0 |"
    assert rows["Other cells"] == "| Other cells | 1 | 0 | 0 | 0 | 1 |"
    assert rows["all"] == "| all | **4** | **2** | **1** | **1** | **1** |"
    # two of five cells ruled out: one within 2 SE of the three left
    assert any("leave 1 of 3 cells (33%) within 2 SE" in line for line in lines)
    assert departures_in_sum(cells.iloc[4:], [], cells.iloc[:0], bounds, placed_cells) == []
