"""Fit the weakly determined layouts to every cell of the dissertation's tables.

The dissertation's figures of 5x5A, 5x5C, 6x6 and 7x7 are lost; their None and Human rows
alone do not pin the cells and labels down. This script looks for the placements that
the rest of the tables (Random, Distance and the ATE teams) make most likely:

1. None/Human filter, exact: a placement fits when the exact mean and σ of the None and
   Human totals over all n! task orders (functions of the Manhattan distances alone) lie
   within 2 standard errors of both orders' rows. For 5×5 every unlabelled placement is
   enumerated (25 × C(24, 4) = 265,650); for 6x6 and 7x7 only the ones the search meets.
   A placement must also keep the prose (`PROSE`): in 5x5A B and D close, in 5x5B C
   the object nearest the start and a first move of its own for every object, in 5x5C C and D
   close, in 7x7 D, E and F close to one another and A and B close ("close": at most 2
   apart, as in the first reconstruction).
2. Screen: a local search from the shipped layout over fitting placements (one object or
   the start moved to an empty cell, or two labels swapped), scored by the Random and
   Distance teams' cells (no model to solve), `--screen-episodes` per configuration.
   With `--enumerate` (5×5 only) every labelled placement that fits and keeps the prose
   is screened instead, by every team (`--screen-teams all`) if asked: where the prose
   leaves few, a search has nothing to miss.
3. Score: the shipped layout and the best few of the search with every team, the ATE
   teams included (their models solved by the grid method, exact at every belief the
   robots meet, through the solver cache, so a rerun reuses them), `--episodes` per
   configuration.

The score of a placement is χ² = Σ z² over every mean cell of its two tables (tasks,
thinking and acting of each teammate, total time and collisions of each team), z from
both sides' σ and episode counts with a floor of 0.05 on the standard error (a cell
the dissertation reports as 2 ± 0 is not infinitely sure). Every team meets the same
seeded episodes for every placement, so differences in χ² are not start-cell noise.
The relative likelihood of the scored placements is exp(−(χ² − χ²_best) / 2).

Run:  .venv/bin/python scripts/fit_layouts.py [--layouts 5x5a,6x6] [--out fit-layouts]
      .venv/bin/python scripts/fit_layouts.py --layouts 5x5b --enumerate --screen-teams all
      .venv/bin/python scripts/fit_layouts.py --layouts 6x6 --candidates GRID,GRID
        --score-seeds 0,1,2   (rescore given placements beside the shipped one)
It writes OUT/fit.json and OUT/fit.md (candidates, scores, confidence, seconds) and
prints the best placement of each layout; it never edits the shipped files.
"""

from __future__ import annotations

import argparse
import functools
import itertools
import json
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

import numpy as np
import pandas as pd

from atepomdp import _io, layouts
from atepomdp.ate.bank import bank_for
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import solver_for
from atepomdp.behaviours import learn_behaviours
from atepomdp.gridworld import Cell, manhattan
from atepomdp.layouts import Layout
from atepomdp.pomdp.protocols import PolicyBank
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.fidelity import DISSERTATION_EPISODES
from atepomdp.simulation import simulate, teams
from atepomdp.simulation.world import ORDERS

WEAK = ("5x5a", "5x5c", "6x6", "7x7")
CLOSE = 2


@dataclass(frozen=True)
class Prose:
    """What the dissertation's text says of a layout's geometry, as conditions on cells."""

    #: pairs of objects (indices: A = 0) at most `CLOSE` apart
    close: tuple[tuple[int, int], ...] = ()
    #: the object nearer the start than every other one
    nearest: int | None = None
    #: every object's trajectory from the start begins with a move of its own
    own_first_moves: bool = False


#: §4.2.2: "B and D located close together" in 5x5A; in 5x5B "moving in any cardinal
#: direction would immediately give away the intention of the human" and "the human
#: starting close to object C"; "C and D are located close together" in 5x5C; §4.2.3
#: and §4.3: "D, E and F being placed close to one another" and the A, B example of 7x7
PROSE: dict[str, Prose] = {
    "5x5a": Prose(close=((1, 3),)),
    "5x5b": Prose(nearest=2, own_first_moves=True),
    "5x5c": Prose(close=((2, 3),)),
    "7x7": Prose(close=((3, 4), (4, 5), (3, 5), (0, 1))),
}
SE_FLOOR = 0.05
SCREEN_TEAMS = ("random", "distance")
#: placements the None and Human rows fit as well, from other distance classes (start
#: points of the search besides the shipped layout)
ALTERNATIVES: dict[str, list[list[str]]] = {
    "5x5a": [
        [".H.A.", ".....", "B.C..", ".....", "D...."],
        ["..H.A", "B..C.", ".....", "D....", "....."],
    ],
    "5x5c": [
        ["H...A", ".B...", ".....", "...C.", "....D"],
        ["H.A..", ".....", ".....", ".....", "B.C.D"],
    ],
    "6x6": [
        ["HA.BC.", "......", ".....D", "......", "..E...", "......"],
        ["..A..B", "......", "....E.", "..H...", "..C...", "...D.."],
    ],
    "7x7": [
        [".H....A", "......B", ".C.....", ".......", "..D.E..", "...F...", "......."],
    ],
}


@dataclass(frozen=True)
class Placement:
    """A start cell and one cell per object, objects named A, B, ... in order."""

    n_rows: int
    n_cols: int
    start: Cell
    objects: tuple[Cell, ...]

    @classmethod
    def of(cls, layout: Layout) -> Placement:
        """The placement of a one-start layout."""
        return cls(layout.n_rows, layout.n_cols, layout.starts[0], tuple(layout.objects.values()))

    @classmethod
    def from_grid(cls, rows: Sequence[str]) -> Placement:
        """The placement a grid of characters draws."""
        start, objects = (0, 0), {}
        for r, row in enumerate(rows):
            for c, ch in enumerate(row):
                if ch == "H":
                    start = (r, c)
                elif ch != ".":
                    objects[ch] = (r, c)
        return cls(len(rows), len(rows[0]), start, tuple(objects[k] for k in sorted(objects)))

    def grid(self) -> list[str]:
        """The grid rows of a layout file."""
        rows = [["."] * self.n_cols for _ in range(self.n_rows)]
        rows[self.start[0]][self.start[1]] = "H"
        for i, (r, c) in enumerate(self.objects):
            rows[r][c] = chr(ord("A") + i) if chr(ord("A") + i) < "H" else chr(ord("A") + i + 1)
        return ["".join(row) for row in rows]

    def text(self) -> str:
        """The grid on one line, rows joined by `/`."""
        return "/".join(self.grid())

    def layout(self, name: str) -> Layout:
        """The placement as a layout named ``name``."""
        return layouts.parse(f"name: {name}\n" + "\n".join(self.grid()) + "\n", source=name)

    def cells(self) -> set[Cell]:
        """Every occupied cell."""
        return {self.start, *self.objects}

    def neighbours(self) -> list[Placement]:
        """One item (the start or an object) moved to an empty cell, or two labels swapped."""
        out = []
        taken = self.cells()
        empty = [
            (r, c) for r in range(self.n_rows) for c in range(self.n_cols) if (r, c) not in taken
        ]
        for cell in empty:
            out.append(Placement(self.n_rows, self.n_cols, cell, self.objects))
            for i in range(len(self.objects)):
                moved = list(self.objects)
                moved[i] = cell
                out.append(Placement(self.n_rows, self.n_cols, self.start, tuple(moved)))
        for i, j in itertools.combinations(range(len(self.objects)), 2):
            swapped = list(self.objects)
            swapped[i], swapped[j] = swapped[j], swapped[i]
            out.append(Placement(self.n_rows, self.n_cols, self.start, tuple(swapped)))
        return out


# --------------------------------------------------------------------------- exact rows


def exact_rows(starts: np.ndarray, objects: np.ndarray) -> np.ndarray:
    """The exact None and Human totals' mean and σ over all n! task orders.

    Args:
        starts: (P, 2) start cells of P placements.
        objects: (P, n, 2) their object cells.

    Returns:
        (P, 4): None mean, None σ, Human mean, Human σ (population σ over the orders).
        None takes 1 step to think and d + 1 to walk and collect each task; the two
        people of Human start together, the first of them picks first when both are
        free, and each picks the next task of the order (random order picks a uniform
        order, so averaging over all orders is exact for both).
    """
    n = objects.shape[1]
    d_start = np.abs(objects - starts[:, None, :]).sum(-1)  # (P, n)
    d_pair = np.abs(objects[:, :, None, :] - objects[:, None, :, :]).sum(-1)  # (P, n, n)
    rows = np.arange(len(starts))
    none_totals, human_totals = [], []
    for order in itertools.permutations(range(n)):
        walk = d_start[:, order[0]] + sum(d_pair[:, order[i], order[i + 1]] for i in range(n - 1))
        none_totals.append(2 * n + walk)
        free = np.ones((len(starts), 2), dtype=int)
        where = np.full((len(starts), 2), -1)
        end = np.zeros(len(starts), dtype=int)
        for task in order:
            who = (free[:, 1] < free[:, 0]).astype(int)
            here = where[rows, who]
            distance = np.where(here < 0, d_start[:, task], d_pair[rows, np.maximum(here, 0), task])
            done = free[rows, who] + distance + 1
            free[rows, who] = done + 1
            where[rows, who] = task
            end = np.maximum(end, done)
        human_totals.append(end)
    none = np.array(none_totals, dtype=float)
    human = np.array(human_totals, dtype=float)
    return np.stack([none.mean(0), none.std(0), human.mean(0), human.std(0)], axis=1)


def table_rows(tables: pd.DataFrame, layout: str) -> np.ndarray:
    """(orders, 4): the dissertation's None mean, σ, Human mean, σ of both orders."""
    out = []
    for order in ORDERS:
        part = tables[
            (tables["layout"] == layout)
            & (tables["order"] == order)
            & (tables["metric"] == "total_time")
        ]
        row = []
        for team in ("none", "human"):
            for statistic in ("mean", "sd"):
                cell = part[(part["team"] == team) & (part["statistic"] == statistic)]
                row.append(float(cell["value"].iloc[0]))
        out.append(row)
    return np.array(out)


def row_z(exact: np.ndarray, theirs: np.ndarray, n: int = DISSERTATION_EPISODES) -> np.ndarray:
    """z of the exact rows against each order's: mean over σ/√n, σ over σ/√(2n) (the
    standard error of a sample σ), for None and Human. (P, orders, 4)."""
    z = np.empty((exact.shape[0], theirs.shape[0], 4))
    for k, row in enumerate(theirs):
        for j in (0, 2):
            sd = exact[:, j + 1]
            z[:, k, j] = (exact[:, j] - row[j]) / (row[j + 1] / math.sqrt(n))
            z[:, k, j + 1] = (sd - row[j + 1]) / np.maximum(sd / math.sqrt(2 * n), 1e-9)
    return z


def fits(placement: Placement, theirs: np.ndarray) -> tuple[bool, float]:
    """Whether the None/Human rows fit (every |z| ≤ 2), and their largest |z|."""
    z = row_z(exact_rows(np.array([placement.start]), np.array([placement.objects])), theirs)
    worst = float(np.abs(z).max())
    return worst <= 2.0, worst


def keeps_prose(placement: Placement, name: str) -> bool:
    """Whether the placement meets every condition the text puts on layout ``name``."""
    prose = PROSE.get(name, Prose())
    cells = placement.objects
    if not all(manhattan(cells[i], cells[j]) <= CLOSE for i, j in prose.close):
        return False
    if prose.nearest is not None:
        near = manhattan(cells[prose.nearest], placement.start)
        if any(manhattan(c, placement.start) <= near for c in cells if c != cells[prose.nearest]):
            return False
    return not prose.own_first_moves or _own_first_moves(
        placement.n_rows, placement.n_cols, placement.start, frozenset(cells)
    )


@functools.cache
def _own_first_moves(n_rows: int, n_cols: int, start: Cell, objects: frozenset[Cell]) -> bool:
    """Whether the person's learned trajectories from the start to the objects begin with
    pairwise different moves (labels do not matter, so once per set of cells)."""
    placement = Placement(n_rows, n_cols, start, tuple(sorted(objects)))
    layout = placement.layout("prose")
    perspective = layout.perspectives()[0]
    firsts = [t.moves[0] for t in learn_behaviours(layout).from_perspective(perspective)]
    return len(set(firsts)) == len(firsts)


def _fitting_5x5(theirs: np.ndarray, n_objects: int) -> Iterable[tuple[Cell, np.ndarray]]:
    """Per start cell of a 5×5 grid, row by row: the unlabelled object cells whose exact
    None/Human rows fit (every |z| ≤ 2), as an (n, n_objects, 2) array."""
    cells = [(r, c) for r in range(5) for c in range(5)]
    for start in cells:
        rest = [c for c in cells if c != start]
        combos = np.array(list(itertools.combinations(rest, n_objects)))
        z = row_z(exact_rows(np.repeat([start], len(combos), axis=0), combos), theirs)
        yield start, combos[np.abs(z).max(axis=(1, 2)) <= 2.0]


def prose_placements(name: str, theirs: np.ndarray, n_objects: int) -> list[Placement]:
    """Every labelled 5×5 placement whose None/Human rows fit and that keeps the prose of
    layout ``name``, in a fixed order (starts and cells row by row, then labellings)."""
    out = []
    for start, fitting in _fitting_5x5(theirs, n_objects):
        for combo in fitting:
            objects = [(int(r), int(c)) for r, c in combo]
            for labelled in itertools.permutations(objects):
                placement = Placement(5, 5, start, labelled)
                if keeps_prose(placement, name):
                    out.append(placement)
    return out


def count_fitting_5x5(theirs: np.ndarray, n_objects: int = 4) -> tuple[int, int]:
    """How many unlabelled 5×5 placements (a start, n object cells) fit the rows, and how
    many of them have two objects at most `CLOSE` apart (so that some labelling keeps a
    one-pair prose)."""
    total = close = 0
    for _, combos in _fitting_5x5(theirs, n_objects):
        pair = np.abs(combos[:, :, None, :] - combos[:, None, :, :]).sum(-1)
        pair[:, np.arange(n_objects), np.arange(n_objects)] = 99
        total += len(combos)
        close += int((pair.min(axis=(1, 2)) <= CLOSE).sum())
    return total, close


# --------------------------------------------------------------------------- scoring


@dataclass
class Score:
    """A placement's χ² over the cells of the teams simulated, with its cells."""

    placement: Placement
    chi2: float
    cells: int
    worst: str
    seconds: float
    detail: pd.DataFrame = field(repr=False, default_factory=pd.DataFrame)


def _cells_of(frame: pd.DataFrame, tables: pd.DataFrame, layout: str) -> pd.DataFrame:
    """Every mean cell of the dissertation's tables that ``frame``'s teams have, with z."""
    rows = []
    dissertation = tables[tables["layout"] == layout]
    sd = dissertation[dissertation["statistic"] == "sd"].set_index(
        ["order", "team", "belief", "teammate", "metric"]
    )["value"]
    means = dissertation[dissertation["statistic"] == "mean"]
    for (order, team, belief), ours in frame.groupby(["order", "team", "belief"], sort=False):
        theirs = means[
            (means["order"] == order) & (means["team"] == team) & (means["belief"] == belief)
        ]
        episodes = ours.drop_duplicates("episode")
        for cell in theirs.itertuples(index=False):
            if pd.isna(cell.value):
                continue
            if cell.teammate:
                values = ours.loc[ours["teammate"] == cell.teammate, cell.metric]
            else:
                values = episodes[cell.metric]
            if values.empty:
                continue
            their_sd = float(sd.get((order, team, belief, cell.teammate, cell.metric), 0.0))
            se = math.sqrt(
                values.std(ddof=0) ** 2 / len(values)
                + their_sd**2 / DISSERTATION_EPISODES
                + SE_FLOOR**2
            )
            z = (float(values.mean()) - float(cell.value)) / se
            rows.append(
                dict(
                    order=order,
                    team=team,
                    belief=belief,
                    teammate=cell.teammate,
                    metric=cell.metric,
                    ours=float(values.mean()),
                    theirs=float(cell.value),
                    z=z,
                )
            )
    return pd.DataFrame(rows)


Banks = Callable[[str], PolicyBank[AteModel]]


def simulate_teams(
    placement: Placement,
    name: str,
    team_names: Iterable[str],
    episodes: int,
    seed_of: Callable[[str, str], int],
) -> pd.DataFrame:
    """The teams' episodes on a placement (as layout ``name``), both orders, the episodes
    of each order and team seeded by ``seed_of(order, team)``; the ATE models are solved
    by the grid method (exact at every belief the robots meet, and never slow), through
    the solver cache."""
    layout = placement.layout(name)
    behaviours = learn_behaviours(layout)
    solve = solver_for("grid")
    banks: dict[str, PolicyBank[AteModel]] = {}

    def policies(bank: str) -> PolicyBank[AteModel]:
        """One bank per name for this placement (solves come from the solver cache)."""
        if bank not in banks:
            banks[bank] = bank_for(behaviours, bank, solve=solve)
        return banks[bank]

    frames = []
    wanted = set(team_names)
    for order in ORDERS:
        for team, belief in teams.groups(order, [t for t in teams.names() if t in wanted]):
            frames.append(
                simulate(
                    layout,
                    team=team,
                    belief=belief or None,
                    order=order,
                    episodes=episodes,
                    seed=seed_of(order, team),
                    behaviours=behaviours,
                    policies=policies,
                )
            )
    return pd.concat(frames, ignore_index=True)


def score(
    placement: Placement,
    name: str,
    team_names: Iterable[str],
    episodes: int,
    seed: int,
    tables: pd.DataFrame,
) -> Score:
    """Simulate the teams on both orders and sum z² over their cells."""
    began = time.perf_counter()
    frame = simulate_teams(placement, name, team_names, episodes, lambda order, team: seed)
    frame["belief"] = frame["belief"].fillna("")
    detail = _cells_of(frame, tables, name)
    worst = detail.loc[detail["z"].abs().idxmax()] if len(detail) else None
    text = (
        f"{worst.team} {worst.belief} {worst.order} {worst.teammate} {worst.metric} "
        f"{worst.z:+.1f}".replace("  ", " ")
        if worst is not None
        else ""
    )
    return Score(
        placement,
        float((detail["z"] ** 2).sum()),
        len(detail),
        text,
        time.perf_counter() - began,
        detail,
    )


# --------------------------------------------------------------------------- search


def search(
    name: str,
    tables: pd.DataFrame,
    episodes: int,
    seed: int,
    steps: int,
    width: int,
    rng: np.random.Generator,
    screen_teams: Sequence[str] = SCREEN_TEAMS,
) -> tuple[list[Score], int]:
    """Local search from the shipped layout and the alternatives, on the screen score.

    Each step scores up to ``width`` fitting neighbours of the best placement so far
    (drawn at random) and moves to the best of them if it improves; the search stops
    when no drawn neighbour improves or after ``steps`` steps. Returns every screened
    placement (best first) and how many neighbours the None/Human filter rejected."""
    theirs = table_rows(tables, name)
    seen: dict[str, Score] = {}
    rejected = 0

    def screen(p: Placement) -> Score:
        """The screen score of a placement (once)."""
        if p.text() not in seen:
            seen[p.text()] = score(p, name, screen_teams, episodes, seed, tables)
        return seen[p.text()]

    starts = [Placement.of(layouts.load(name))] + [
        Placement.from_grid(g) for g in ALTERNATIVES.get(name, [])
    ]
    for start in starts:
        current = screen(start)
        for _ in range(steps):
            pool = current.placement.neighbours()
            order = rng.permutation(len(pool))
            tried: list[Score] = []
            for i in order:
                candidate = pool[int(i)]
                if candidate.text() in seen:
                    continue
                ok, _ = fits(candidate, theirs)
                if not ok or not keeps_prose(candidate, name):
                    rejected += 1
                    continue
                tried.append(screen(candidate))
                if len(tried) >= width:
                    break
            if not tried:
                break
            best = min(tried, key=lambda s: s.chi2)
            if best.chi2 >= current.chi2:
                break
            current = best
    return sorted(seen.values(), key=lambda s: s.chi2), rejected


def distinct(scores: Iterable[Score]) -> list[Score]:
    """The scores in their order, each outcome once: placements whose cells all came out
    the same (mirror images and shifts the simulation cannot tell apart) are kept at the
    first of them, so that the few placements scored in full differ."""
    seen: set[tuple[float, ...]] = set()
    out = []
    for s in scores:
        key = tuple(np.round(s.detail["ours"].to_numpy(float), 9)) if len(s.detail) else ()
        if key not in seen:
            seen.add(key)
            out.append(s)
    return out


def confidence(scores: Sequence[Score]) -> list[float]:
    """Relative likelihoods exp(−(χ² − χ²_best)/2), normalised over the scored placements."""
    best = min(s.chi2 for s in scores)
    weights = [math.exp(-(s.chi2 - best) / 2) for s in scores]
    total = sum(weights)
    return [w / total for w in weights]


def fit_layout(
    name: str, tables: pd.DataFrame, args: argparse.Namespace, rng: np.random.Generator
) -> dict[str, object]:
    """Search and score one layout; its record for fit.json."""
    began = time.perf_counter()
    theirs = table_rows(tables, name)
    shipped = Placement.of(layouts.load(name))
    screen_teams = teams.names() if args.screen_teams == "all" else args.screen_teams.split(",")
    fitting = count_fitting_5x5(theirs, len(shipped.objects)) if shipped.n_rows == 5 else None
    named = [Placement.from_grid(g.split("/")) for g in args.candidates.split(",") if g]
    if named:
        screened, rejected = [], 0
    elif args.enumerate:
        if shipped.n_rows != 5:
            raise SystemExit(f"--enumerate: {name} is not 5x5 (its placements are too many)")
        pool = prose_placements(name, theirs, len(shipped.objects))
        screened = []
        for number, placement in enumerate(pool, 1):
            screened.append(
                score(placement, name, screen_teams, args.screen_episodes, args.seed, tables)
            )
            if number % 20 == 0 or number == len(pool):
                print(f"{name}: screened {number} of {len(pool)}", flush=True)
        screened.sort(key=lambda s: s.chi2)
        rejected = 0
    else:
        screened, rejected = search(
            name,
            tables,
            args.screen_episodes,
            args.seed,
            args.steps,
            args.width,
            rng,
            screen_teams,
        )
    others = [s.placement for s in distinct(screened) if s.placement != shipped]
    chosen = [shipped, *(named or others[: args.top])]
    seeds = [int(x) for x in args.score_seeds.split(",")] if args.score_seeds else [args.seed]
    by_seed: dict[str, list[float]] = {}
    full = []
    for placement in chosen:
        runs = [score(placement, name, teams.names(), args.episodes, k, tables) for k in seeds]
        if runs[0].cells == 0:
            continue
        by_seed[placement.text()] = [round(r.chi2, 2) for r in runs]
        mean = float(np.mean([r.chi2 for r in runs]))
        full.append(
            Score(placement, mean, runs[0].cells, runs[0].worst, sum(r.seconds for r in runs))
        )
    weights = confidence(full)
    ranked = sorted(zip(full, weights, strict=True), key=lambda sw: sw[0].chi2)
    screen_of = {s.placement.text(): s for s in screened}
    record: dict[str, object] = {
        "layout": name,
        "shipped": shipped.text(),
        "fitting_unlabelled_5x5": fitting,
        "screened": len(screened),
        "rejected_by_none_human": rejected,
        "screen": [
            {"grid": s.placement.text(), "chi2": round(s.chi2, 2), "cells": s.cells}
            for s in (screened if args.enumerate else screened[:12])
        ],
        "scored": [
            {
                "grid": s.placement.text(),
                "shipped": s.placement == shipped,
                "chi2": round(s.chi2, 2),
                "chi2_by_seed": by_seed[s.placement.text()],
                "cells": s.cells,
                "screen_chi2": round(screen_of[s.placement.text()].chi2, 2)
                if s.placement.text() in screen_of
                else None,
                "none_human_max_z": round(fits(s.placement, theirs)[1], 2),
                "likelihood": round(w, 4),
                "worst": s.worst,
                "seconds": round(s.seconds, 1),
            }
            for s, w in ranked
        ],
        "best": ranked[0][0].placement.text(),
        "seconds": round(time.perf_counter() - began, 1),
    }
    return record


def markdown(records: Sequence[dict[str, object]], args: argparse.Namespace) -> str:
    """The fit's report: per layout the scored candidates and the best."""
    screened = "every fitting placement that keeps the prose" if args.enumerate else "search"
    screen = (
        "none (the placements given, scored beside the shipped one)"
        if args.candidates
        else f"{args.screen_teams} ({screened}), {args.screen_episodes} episodes per configuration"
    )
    lines = [
        "# Layout fit",
        "",
        f"Screen: {screen}; "
        f"score: every team, {args.episodes} episodes; seed {args.seed}"
        f"{f' (score: mean over seeds {args.score_seeds})' if args.score_seeds else ''}. "
        "χ² = Σ z² over "
        f"every mean cell of both tables (standard error floor {SE_FLOOR}).",
        "",
    ]
    for record in records:
        lines += [f"## {record['layout']}", ""]
        if record["fitting_unlabelled_5x5"] is not None:
            fitting, n_close = cast(tuple[int, int], record["fitting_unlabelled_5x5"])
            lines.append(
                f"Unlabelled placements the None/Human rows fit: {fitting} of 265,650, "
                f"{n_close} of them with two objects at most {CLOSE} apart."
            )
        lines += [
            f"Screened {record['screened']} placements; the None/Human filter and the "
            f"prose rejected {record['rejected_by_none_human']} neighbours. "
            f"{record['seconds']} s.",
            "",
            "| grid | shipped | χ² (cells; per seed) | screen χ² | None/Human max abs z | "
            "likelihood | worst cell |",
            "|---|---|---:|---:|---:|---:|---|",
        ]
        for row in record["scored"]:  # type: ignore[attr-defined]
            lines.append(
                f"| `{row['grid']}` | {'yes' if row['shipped'] else ''} | "
                f"{row['chi2']} ({row['cells']}; {', '.join(map(str, row['chi2_by_seed']))}) | "
                f"{row['screen_chi2']} | "
                f"{row['none_human_max_z']} | {row['likelihood']:.3f} | {row['worst']} |"
            )
        lines += ["", f"Best: `{record['best']}`.", ""]
    return "\n".join(lines) + "\n"


def main() -> None:
    """Parse the options, fit each layout, write fit.json and fit.md."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", default=",".join(WEAK))
    parser.add_argument("--screen-episodes", type=int, default=100)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--steps", type=int, default=4, help="search steps per start")
    parser.add_argument("--width", type=int, default=12, help="neighbours scored per step")
    parser.add_argument("--top", type=int, default=3, help="searched placements fully scored")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--enumerate",
        action="store_true",
        help="screen every fitting placement that keeps the prose (5x5 only) instead of searching",
    )
    parser.add_argument(
        "--score-seeds",
        default="",
        help="seeds of the full scoring, comma-separated; χ² is their mean (default: --seed)",
    )
    parser.add_argument(
        "--screen-teams",
        default=",".join(SCREEN_TEAMS),
        help="teams of the screen, comma-separated, or 'all' (default: random,distance)",
    )
    parser.add_argument(
        "--candidates",
        default="",
        help="score these placements (grids, rows joined by '/', comma-separated) beside "
        "the shipped one, without a screen (one layout)",
    )
    parser.add_argument("--out", type=Path, default=Path("fit-layouts"))
    args = parser.parse_args()
    if args.candidates and "," in args.layouts:
        parser.error("--candidates are placements of one layout: give one in --layouts")
    tables = load_dissertation_tables()
    rng = np.random.default_rng(args.seed)
    began = time.perf_counter()
    records = []
    for name in args.layouts.split(","):
        record = fit_layout(name, tables, args, rng)
        records.append(record)
        print(f"{name}: best {record['best']} ({record['seconds']} s)", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    summary = {"seconds": round(time.perf_counter() - began, 1), "layouts": records}
    _io.write_text(args.out / "fit.json", json.dumps(summary, indent=1) + "\n")
    _io.write_text(args.out / "fit.md", markdown(records, args))
    print(f"wrote {args.out}/fit.md in {summary['seconds']} s")


if __name__ == "__main__":
    main()
