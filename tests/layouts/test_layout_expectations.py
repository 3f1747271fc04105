"""None and Human depend on geometry alone: their expectations over all n! task orders,
computed here from breadth-first distances, against the simulation episode by episode and
against the dissertation's None and Human rows (both orders, mean and σ)."""

from __future__ import annotations

import itertools
import math
from collections import deque

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.behaviours import learn_behaviours
from atepomdp.report.data import load_dissertation_tables
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.world import World


def bfs(n_rows: int, n_cols: int, start: tuple[int, int]) -> dict[tuple[int, int], int]:
    """Steps from ``start`` to every cell of an open grid, by breadth-first search."""
    far = {start: 0}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            cell = (r + dr, c + dc)
            if 0 <= cell[0] < n_rows and 0 <= cell[1] < n_cols and cell not in far:
                far[cell] = far[(r, c)] + 1
                queue.append(cell)
    return far


def totals(name: str) -> dict[tuple[str, ...], tuple[int, int]]:
    """Per task order: the None total (1 step to think, distance + 1 to walk and collect,
    per task) and the Human total (two people from the start, the first of them picks
    first when both are free, each the next task of the order)."""
    layout = layouts.load(name)
    places = {"H": layout.starts[0], **layout.objects}
    far = {p: bfs(layout.n_rows, layout.n_cols, cell) for p, cell in places.items()}
    out = {}
    for order in itertools.permutations(layout.tasks):
        here, none = "H", 0
        for task in order:
            none += 1 + far[here][places[task]] + 1
            here = task
        free, where, end = [1, 1], ["H", "H"], 0
        for task in order:
            who = 1 if free[1] < free[0] else 0
            done = free[who] + far[where[who]][places[task]] + 1
            free[who], where[who], end = done + 1, task, max(end, done)
        out[order] = (none, end)
    return out


@pytest.mark.parametrize("name", layouts.CHAPTER_4)
def test_simulation_gives_the_enumerated_totals_for_every_order(name: str) -> None:
    """Arranged order walks every permutation: each episode's total is the enumerated one."""
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
    for order, (none, human) in totals(name).items():
        for team, expected in (("none", none), ("human", human)):
            world = World(layout, behaviours, list(order), arranged=True)
            rows = run_episode(world, make_team(team, behaviours), "H", np.random.default_rng(0))
            assert rows[0]["total_time"] == expected, (name, team, order)


@pytest.mark.parametrize("name", layouts.CHAPTER_4)
def test_enumerated_expectations_fit_the_dissertations_rows(name: str) -> None:
    """The exact mean over all n! orders lies within 2 standard errors of both tables'
    None and Human means (σ/√20), and the exact σ within 2 standard errors of a sample σ
    (σ/√40) of their σ."""
    values = np.array(list(totals(name).values()), dtype=float)
    tables = load_dissertation_tables()
    rows = tables[(tables["layout"] == name) & (tables["metric"] == "total_time")]
    for column, team in enumerate(("none", "human")):
        mean, sd = values[:, column].mean(), values[:, column].std()
        for order in ("random", "arranged"):
            part = rows[(rows["team"] == team) & (rows["order"] == order)]
            their_mean = float(part[part["statistic"] == "mean"]["value"].iloc[0])
            their_sd = float(part[part["statistic"] == "sd"]["value"].iloc[0])
            assert abs(mean - their_mean) <= 2 * their_sd / math.sqrt(20), (team, order, mean)
            assert abs(sd - their_sd) <= 2 * sd / math.sqrt(40), (team, order, sd)


def test_sample_enumeration_by_hand() -> None:
    """Sample: every corner 4 from H and 4 or 8 from the others; None's walk is
    4 + (4 or 8) + ... : mean 28 over the 24 orders (4 thinking, 4 collects, 20 walking)."""
    values = np.array(list(totals("sample").values()), dtype=float)
    assert len(values) == 24
    assert values[:, 0].mean() == 28.0
    assert set(values[:, 0]) == {24.0, 28.0, 32.0}
