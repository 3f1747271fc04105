"""How far the robot teams' cells can move with the layout, over the placements the None
and Human rows allow.

The figures of the layouts off Sample are lost, and their None and Human rows leave the
placement open (docs/layouts.md). Whether a cell that departs from the dissertation's
tables is a matter of the reconstruction or of the rules is a question this script
answers with numbers:

1. Draw placements uniformly among those that fit: a start cell and the objects on
   distinct cells, drawn at random, kept when the exact None and Human rows (mean and σ
   over every task order, `fit_layouts.exact_rows`) lie within 2 standard errors of both
   of the dissertation's orders. The labels are those of the draw, so every labelling is
   as likely; the text's hints on which objects are close are not imposed (a wider set,
   so a bound over it is a bound over the narrower one too).
2. Simulate the robot teams on each, both orders, with the reproduction's episodes and
   seeds: Distance (no model to solve) on every drawn placement, the ATE teams on the
   first ``--ate-placements`` of them (their models solved by the grid method, which
   agrees with the exact policy at every belief the robots meet, through the solver
   cache). Compare their cells (robot thinking, total time, collisions) with the
   dissertation's as the report's fidelity section does (z from both sides' σ and
   episode counts).
3. Per cell: the range of our means over the placements (with a placement at each end),
   the z nearest to 0, and how many placements bring it within 2 SE; per team and table,
   how many bring all of its cells within 2 SE at once.

A cell that no placement brings within 2 SE departs because of the rules, not the layout.

Run:  .venv/bin/python scripts/bound_teams.py [--placements 200] [--ate-placements 40]
      [--episodes 20] [--layouts 5x5a,5x5b,5x5c,6x6,7x7] [--out team-bounds] [--ship]
It writes OUT/LAYOUT/placements.csv (per placement and cell) and OUT/LAYOUT/draws.csv,
then summarises every layout under OUT into OUT/bounds.csv (per cell) and OUT/bounds.md;
``--ship`` also writes the per-cell file the report reads
(atepomdp/data/placement_bounds.csv). ``--summarise`` only summarises (layouts run
apart, e.g. two at a time, share one OUT).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from fit_layouts import Placement, exact_rows, row_z, simulate_teams, table_rows

from atepomdp import layouts
from atepomdp._io import write_text
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.fidelity import WITHIN, fidelity_cells

OFF_SAMPLE = ("5x5a", "5x5b", "5x5c", "6x6", "7x7")
#: the robot teams' cells of the fidelity section
METRICS = ("thinking", "total_time", "collisions")
ATE_TEAMS = ("ate-d", "ate-s")
SHIPPED = Path(__file__).resolve().parents[1] / "atepomdp" / "data" / "placement_bounds.csv"
#: random placements drawn per round of the rejection sampling
DRAW = 20_000
KEY = ["layout", "order", "team", "belief", "metric"]


def draw_fitting(
    name: str, count: int, tables: pd.DataFrame, rng: np.random.Generator, rounds: int = 500
) -> tuple[list[Placement], int]:
    """Up to ``count`` placements drawn uniformly among those whose exact None and Human
    rows fit the dissertation's (every |z| ≤ 2), without repeats, in the order drawn; and
    how many random placements were drawn to find them."""
    shipped = Placement.of(layouts.load(name))
    n_rows, n_cols, n = shipped.n_rows, shipped.n_cols, len(shipped.objects)
    theirs = table_rows(tables, name)
    found: dict[str, Placement] = {}
    drawn = 0
    for _ in range(rounds):
        picks = np.argsort(rng.random((DRAW, n_rows * n_cols)), axis=1)[:, : n + 1]
        cells = np.stack([picks // n_cols, picks % n_cols], axis=-1)
        z = row_z(exact_rows(cells[:, 0], cells[:, 1:]), theirs)
        for i in np.flatnonzero(np.abs(z).max(axis=(1, 2)) <= 2.0):
            start = (int(cells[i, 0, 0]), int(cells[i, 0, 1]))
            objects = tuple((int(r), int(c)) for r, c in cells[i, 1:])
            placement = Placement(n_rows, n_cols, start, objects)
            found.setdefault(placement.text(), placement)
            if len(found) == count:
                return list(found.values()), drawn + int(i) + 1
        drawn += DRAW
    return list(found.values()), drawn


def robot_cells(
    placement: Placement,
    name: str,
    team_names: tuple[str, ...],
    episodes: int,
    seed: int,
    tables: pd.DataFrame,
) -> pd.DataFrame:
    """The fidelity cells of the given robot teams (both orders) on one placement, with
    the episodes' seeds of a reproduction (so the shipped layout's are the report's)."""
    frame = simulate_teams(
        placement,
        name,
        team_names,
        episodes,
        lambda order, team: configuration_seed(seed, Configuration(name, order, team)),
    )
    cells = fidelity_cells(frame, tables)
    return cells[cells["team"].isin(team_names) & cells["metric"].isin(METRICS)]


def shipped_cells(
    per_placement: pd.DataFrame, args: argparse.Namespace, tables: pd.DataFrame
) -> pd.Series:
    """Our cells on each layout as shipped now, by `KEY`: from the runs when the shipped
    placement is among them (drawn, or run as the shipped one), else simulated now (a
    layout changed since its run)."""
    frames = []
    for name in dict.fromkeys(per_placement["layout"]):
        text = Placement.of(layouts.load(name)).text()
        mine = per_placement[
            (per_placement["layout"] == name) & (per_placement["placement"] == text)
        ]
        if mine.empty or not mine["team"].isin(ATE_TEAMS).any():
            placement = Placement.of(layouts.load(name))
            mine = robot_cells(
                placement, name, ("distance", *ATE_TEAMS), args.episodes, args.seed, tables
            )
        frames.append(mine.drop_duplicates(KEY))
    return pd.concat(frames).set_index(KEY)["ours"]


def bounds(per_placement: pd.DataFrame, shipped: pd.Series) -> pd.DataFrame:
    """Per cell: the dissertation's value, the shipped layout's (``shipped``, by `KEY`),
    our range over the drawn placements (with a placement at each end, so that a reader
    can rerun it), the z nearest to 0, and how many placements bring it within 2 SE; and
    per team and table how many bring all of that team's cells within 2 SE."""
    drawn = per_placement[per_placement["drawn"]]
    inside = drawn.assign(inside=drawn["z"].abs() <= WITHIN)
    whole = inside.groupby(["layout", "order", "team", "belief", "placement"])["inside"].all()
    rows = []
    for key, part in drawn.groupby(KEY, sort=False):
        layout, order, team, belief, metric = key
        rows.append(
            dict(
                table=part["table"].iloc[0],
                layout=layout,
                order=order,
                team=team,
                belief=belief,
                metric=metric,
                theirs=part["theirs"].iloc[0],
                theirs_sd=part["theirs_sd"].iloc[0],
                shipped=float(shipped.get(key, np.nan)),
                low=part["ours"].min(),
                high=part["ours"].max(),
                low_placement=part.loc[part["ours"].idxmin(), "placement"],
                high_placement=part.loc[part["ours"].idxmax(), "placement"],
                nearest_z=part["z"].loc[part["z"].abs().idxmin()],
                within=int((part["z"].abs() <= WITHIN).sum()),
                placements=part["placement"].nunique(),
                team_within=int(whole.loc[(layout, order, team, belief)].sum()),
            )
        )
    return pd.DataFrame(rows)


def markdown(
    summary: pd.DataFrame, drawn: dict[str, tuple[int, int]], args: argparse.Namespace
) -> str:
    """The per-cell bounds as a table."""
    lines = [
        "# The robot teams over the placements the None and Human rows allow",
        "",
        f"{args.episodes} episodes per order and placement, seed {args.seed}; placements drawn "
        "uniformly among those whose exact None and Human rows fit both orders' within 2 SE; "
        "Distance on every one, the ATE teams on the first of them.",
        "",
    ]
    for name, (found, tried) in drawn.items():
        lines.append(f"- {name}: {found} fitting placements from {tried:,} random draws")
    lines += [
        "",
        "| table | layout | order | team | cell | dissertation | shipped | range over "
        "placements | nearest z | within 2 SE | the team's cells all within |",
        "|---|---|---|---|---|---:|---:|---|---:|---:|---:|",
    ]
    for row in summary.itertuples(index=False):
        lines.append(
            f"| {row.table} | {row.layout} | {row.order} | {row.team} {row.belief} | "
            f"{row.metric} | {row.theirs:.2f} ± {row.theirs_sd:.2f} | {row.shipped:.2f} | "
            f"{row.low:.2f} – {row.high:.2f} | {row.nearest_z:+.2f} | "
            f"{row.within} of {row.placements} | {row.team_within} |"
        )
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> None:
    """Draw and simulate each layout's placements, into OUT/LAYOUT/placements.csv (the
    cells of every placement) and OUT/LAYOUT/draws.csv. Each layout has a random stream
    of its own, so layouts run apart (in parallel, or later) give the same files."""
    tables = load_dissertation_tables()
    began = time.perf_counter()
    for name in args.layouts.split(","):
        rng = np.random.default_rng([args.seed, *name.encode()])
        shipped = Placement.of(layouts.load(name))
        placements, tried = draw_fitting(name, args.placements, tables, rng)
        frames = []
        for i, placement in enumerate([shipped, *placements]):
            chosen = ("distance", *ATE_TEAMS) if i <= args.ate_placements else ("distance",)
            cells = robot_cells(placement, name, chosen, args.episodes, args.seed, tables)
            frames.append(cells.assign(placement=placement.text(), drawn=i > 0))
            if i % 20 == 0:
                print(
                    f"{name}: {i} of {len(placements)} placements "
                    f"({time.perf_counter() - began:.0f} s)",
                    flush=True,
                )
        folder = args.out / name
        folder.mkdir(parents=True, exist_ok=True)
        draws = pd.DataFrame([dict(layout=name, found=len(placements), drawn=tried)])
        write_text(folder / "draws.csv", draws.to_csv(index=False))
        write_text(folder / "placements.csv", pd.concat(frames).to_csv(index=False))
        print(f"{name}: {len(placements)} placements from {tried:,} draws", flush=True)


def load_runs(out: Path) -> tuple[pd.DataFrame, dict[str, tuple[int, int]]]:
    """Every layout's per-placement cells and draws under ``out``."""
    folders = sorted(p.parent for p in out.glob("*/placements.csv"))
    per_placement = pd.concat(
        [
            pd.read_csv(f / "placements.csv", keep_default_na=False, dtype={"table": str})
            for f in folders
        ],
        ignore_index=True,
    )
    per_placement["drawn"] = per_placement["drawn"].astype(str) == "True"
    draws = pd.concat([pd.read_csv(f / "draws.csv") for f in folders])
    drawn = {r.layout: (int(r.found), int(r.drawn)) for r in draws.itertuples(index=False)}
    return per_placement, drawn


def main() -> None:
    """Draw the placements of each layout and simulate the robot teams on them (or
    summarise an earlier run), write the bounds."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", default=",".join(OFF_SAMPLE))
    parser.add_argument("--placements", type=int, default=200, help="per layout (Distance)")
    parser.add_argument(
        "--ate-placements", type=int, default=40, help="per layout, of those (ATE teams)"
    )
    parser.add_argument("--episodes", type=int, default=20, help="per order and placement")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("team-bounds"))
    parser.add_argument("--ship", action="store_true", help=f"also write {SHIPPED}")
    parser.add_argument(
        "--summarise",
        action="store_true",
        help="only summarise the runs already under OUT",
    )
    args = parser.parse_args()
    began = time.perf_counter()
    if not args.summarise:
        run(args)
    per_placement, drawn = load_runs(args.out)
    summary = bounds(per_placement, shipped_cells(per_placement, args, load_dissertation_tables()))
    write_text(args.out / "bounds.csv", summary.to_csv(index=False))
    write_text(args.out / "bounds.md", markdown(summary, drawn, args))
    if args.ship:
        header = (
            "# The robot teams' cells over placements that fit the None and Human rows:\n"
            f"# scripts/bound_teams.py --placements {args.placements} --ate-placements "
            f"{args.ate_placements} --episodes {args.episodes} --seed {args.seed}\n"
        )
        write_text(SHIPPED, header + summary.to_csv(index=False, float_format="%.4f"))
    print(f"wrote {args.out}/bounds.md in {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
