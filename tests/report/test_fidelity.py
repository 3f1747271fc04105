"""The cell-by-cell comparison with the dissertation's tables: which cells there are, the
z-score from both sides' σ and episode counts, and the shares within 2 SE."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from atepomdp import layouts
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.fidelity import fidelity_cells, shares, verdicts_with_theirs_in, z_score
from atepomdp.report.findings import FINDINGS, verdict
from atepomdp.report.summaries import summarise_dissertation
from atepomdp.simulation import teams
from atepomdp.simulation.world import ORDERS


def _frame(total: list[float], thinking: list[float]) -> pd.DataFrame:
    """Episodes of every dissertation team on every layout and order: the robot team's
    totals and robot thinking as given per episode, collisions 1 each."""
    rows = []
    for layout in layouts.CHAPTER_4:
        for order in ORDERS:
            for team, belief in teams.groups(order):
                if teams.get(team).full:
                    continue
                mates = list(teams.get(team).people) + (
                    ["robot"] if teams.get(team).has_robot else []
                )
                for episode, (t, k) in enumerate(zip(total, thinking, strict=True)):
                    for mate in mates:
                        rows.append(
                            dict(
                                layout=layout,
                                order=order,
                                team=team,
                                belief=belief,
                                collision_cost=1,
                                episode=episode,
                                teammate=mate,
                                tasks=2,
                                thinking=k if mate == "robot" else 2,
                                acting=10,
                                warning=0,
                                total_time=t,
                                collisions=1,
                                resets=0,
                            )
                        )
    return pd.DataFrame(rows)


def test_z_by_hand() -> None:
    # 15 ± 1 over 4 episodes against 14.95 ± 1.63 over 20: SE = sqrt(1/4 + 1.63²/20)
    assert z_score(15, 1, 4, 14.95, 1.63, 20) == pytest.approx(0.05 / math.sqrt(0.25 + 0.132845))
    assert z_score(4, 0, 20, 4, 0, 20) == 0.0
    assert z_score(2, 0, 20, 1.9, 0, 20) == math.inf
    assert z_score(1.9, 0, 20, 2, 0, 20) == -math.inf


def test_every_table_has_its_cells() -> None:
    """204 cells: per random-order table None and Human totals and 6 robot teams × 3; per
    arranged table 2 + 4 × 3 (no S); 6 layouts."""
    cells = fidelity_cells(_frame([16.0, 18.0], [4.0, 6.0]), load_dissertation_tables())
    assert len(cells) == 6 * ((2 + 6 * 3) + (2 + 4 * 3)) == 204
    assert set(cells["metric"]) == {"total_time", "collisions", "thinking"}
    assert not ((cells["team"].isin(["none", "human"])) & (cells["metric"] != "total_time")).any()


def test_a_cell_against_table_4_1() -> None:
    """Distance on Sample, random order: totals 16 and 18 (17 ± 1, 2 episodes) against the
    dissertation's 14.95 ± 1.63 (20 episodes)."""
    cells = fidelity_cells(_frame([16.0, 18.0], [4.0, 6.0]), load_dissertation_tables())
    row = cells[
        (cells["table"] == "4.1")
        & (cells["team"] == "distance")
        & (cells["metric"] == "total_time")
    ].iloc[0]
    assert (row.ours, row.ours_sd, row.ours_n, row.theirs, row.theirs_sd) == (17, 1, 2, 14.95, 1.63)
    assert row.z == pytest.approx((17 - 14.95) / math.sqrt(1 / 2 + 1.63**2 / 20))
    thinking = cells[
        (cells["table"] == "4.1") & (cells["team"] == "distance") & (cells["metric"] == "thinking")
    ].iloc[0]
    assert thinking.ours == 5 and thinking.theirs == 4  # 5 ± 1 against 4.00 ± 0.00
    assert thinking.z == pytest.approx(1 / math.sqrt(1 / 2))


def test_shares_count_cells_within_two_se() -> None:
    cells = pd.DataFrame(
        dict(
            team=["random", "random", "none"],
            belief=["", "", ""],
            layout=["a", "b", "a"],
            z=[1.9, -2.1, np.inf],
        )
    )
    assert shares(cells).loc["all"].tolist() == [1, 3, pytest.approx(1 / 3)]
    by_layout = shares(cells, "layout")
    assert by_layout.loc["a", "within"] == 1 and by_layout.loc["a", "cells"] == 2
    assert shares(cells, "team").loc["Random", "within"] == 1


def test_putting_their_means_in_a_cell_restores_their_verdict() -> None:
    """The dissertation's own summary, with Distance's total on 7x7 (random order) made
    faster than Human's, breaks "no robot team reaches Human"; the same cell set back to
    the dissertation's mean gives every verdict on the dissertation's numbers again."""
    tables = load_dissertation_tables()
    theirs = summarise_dissertation(tables)
    expected = [verdict(f.test(theirs)) for f in FINDINGS]
    where = (
        (theirs["layout"] == "7x7") & (theirs["order"] == "random") & (theirs["team"] == "distance")
    )
    broken = theirs.copy()
    broken.loc[where, "total"] = 5.0
    no_cells = pd.DataFrame(columns=["layout", "order", "team", "belief", "metric", "theirs"])
    broken_verdicts = verdicts_with_theirs_in(broken, no_cells)
    assert broken_verdicts[0] != expected[0]  # "None of the robot teams reaches Human"
    cell = pd.DataFrame(
        [
            dict(
                layout="7x7",
                order="random",
                team="distance",
                belief="",
                metric="total_time",
                theirs=float(theirs.loc[where, "total"].iloc[0]),
            )
        ]
    )
    assert verdicts_with_theirs_in(broken, cell) == expected
    assert verdicts_with_theirs_in(broken, cell, FINDINGS[:1]) == expected[:1]
