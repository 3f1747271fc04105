"""Which readings of the dissertation's Distance rule give its Distance numbers.

The text says of Distance only that it "calculates the distance of human from an object
and if that distance is less than a threshold level, then that is taken as the object the
human is trying to collect" (§4.1.2), that in arranged order it "does update its task
knowledge based on the human's perceived task" (§4.2.1), and that off Sample it collides
when "the human is moving past objects" (§4.2.3). The metric, the threshold, whether the
distance must be shrinking, whether the inferred task leaves the robot's list, and in
arranged order which objects are candidates are all left open. This script runs every
combination of those choices (a reading) on the shipped layouts with the reproduction's
episodes and seeds, and compares Distance's cells (robot thinking, total time,
collisions) with the dissertation's as the report's fidelity section does. The
readings of random order and of arranged order decide different tables, so each order's
readings are scored apart.

The question it answers with numbers: does any reading put both Sample's cells (known
layout) and the other layouts' cells within 2 SE, or do the ones that fit Sample miss
off Sample? The reproduction's own rule is among the readings (marked), and its row
must repeat the report's cells.

Then, since the layouts off Sample are only partly determined, the readings that keep
Sample's cells run on drawn placements too (``--placements N``: the first N that
scripts/bound_teams.py draws per layout, among those whose exact None and Human rows fit):
does any reading fit on the placement that suits it best?

Run:  .venv/bin/python scripts/distance_readings.py --episodes 200 [--seed 0]
      [--out distance-readings] [--ship]
      .venv/bin/python scripts/distance_readings.py --placements 100 --episodes 20 [--ship]
The first writes OUT/readings.csv (one row per reading), OUT/cells.csv and
OUT/readings.md; the second (which reads the shipped readings file) OUT/placements.csv
(every reading, placement and cell), OUT/placed.csv (per reading and layout, the best
placement and the one that collides most) and OUT/placed_cells.csv (per cell, over every
reading and placement). ``--ship`` also writes the files the report reads
(atepomdp/data/distance_readings.csv; distance_readings_placed.csv and
distance_readings_cells.csv). 200 episodes took about 7 minutes on one core; 100
placements per layout about 35.
"""

from __future__ import annotations

import argparse
import itertools
import math
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from bound_teams import draw_fitting

from atepomdp import layouts
from atepomdp._io import write_text
from atepomdp.behaviours import learn_behaviours
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.gridworld import Cell
from atepomdp.layouts import Layout
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.departures import load_distance_readings
from atepomdp.report.fidelity import WITHIN, fidelity_cells
from atepomdp.simulation import teams
from atepomdp.simulation.loop import SimulationConfig, episode_setup, run_episode
from atepomdp.simulation.metrics import episode_frame
from atepomdp.simulation.robots import DistanceRobot
from atepomdp.simulation.world import View

LAYOUTS = ("sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7")
OFF_SAMPLE = LAYOUTS[1:]
DATA = Path(__file__).resolve().parents[1] / "atepomdp" / "data"
SHIPPED = DATA / "distance_readings.csv"
SHIPPED_PLACED = DATA / "distance_readings_placed.csv"
SHIPPED_CELLS = DATA / "distance_readings_cells.csv"

METRICS: dict[str, Callable[[Cell, Cell], float]] = {
    "manhattan": lambda a, b: abs(a[0] - b[0]) + abs(a[1] - b[1]),
    "euclidean": lambda a, b: math.hypot(a[0] - b[0], a[1] - b[1]),
    "chebyshev": lambda a, b: max(abs(a[0] - b[0]), abs(a[1] - b[1])),
}
#: "less than" thresholds that each admit a different set of cells, per metric
THRESHOLDS = {
    "manhattan": (1, 2, 3, 4, 5),
    "euclidean": (1.2, 1.7, 2.1, 2.5, 2.9, 3.1, 3.4),
    "chebyshev": (1, 2, 3),
}


@dataclass(frozen=True)
class Reading:
    """One reading of the rule. ``candidates``: which objects the person may be heading
    for (``list``: every task on the robot's list; ``next``: arranged order only, the next
    task of the order still on it). ``shrinking``: the person's distance to it must have
    shrunk this step. ``update``: the inferred task leaves the robot's list (arranged
    order always updates, as the text says)."""

    order: str
    metric: str
    threshold: float
    candidates: str
    shrinking: bool
    update: bool

    def text(self) -> str:
        """The reading in a few words, for the tables: `Manhattan < 3, any task of its
        list, any direction, list kept`."""
        parts = [f"{self.metric.capitalize()} < {self.threshold:g}"]
        parts.append(
            "next task of the order" if self.candidates == "next" else "any task of its list"
        )
        parts.append("distance shrinking" if self.shrinking else "any direction")
        if self.order == "random":
            parts.append("inferred task leaves the list" if self.update else "list kept")
        return ", ".join(parts)

    @property
    def ours(self) -> bool:
        """Whether this is the reproduction's own rule."""
        if self.metric != "manhattan" or self.shrinking:
            return False
        if self.order == "random":
            return self.threshold == 3 and self.candidates == "list" and not self.update
        return self.threshold == 2 and self.candidates == "next"


def readings() -> Iterator[Reading]:
    """Every reading the text leaves open, random order's then arranged order's."""
    for metric, thresholds in THRESHOLDS.items():
        for threshold, shrinking in itertools.product(thresholds, (False, True)):
            for update in (False, True):
                yield Reading("random", metric, threshold, "list", shrinking, update)
    for metric, thresholds in THRESHOLDS.items():
        for threshold, shrinking in itertools.product(thresholds, (False, True)):
            for candidates in ("next", "list"):
                yield Reading("arranged", metric, threshold, candidates, shrinking, True)


class ReadingRobot(DistanceRobot):
    """The project's Distance robot with its inference replaced by a reading's (its
    choice of its own task, and its re-pick after a warning, are the robot's)."""

    def __init__(self, reading: Reading) -> None:
        super().__init__("robot")
        self.reading = reading
        self.distance = METRICS[reading.metric]

    def think(self, view: View) -> str | None:
        """The robot's thinking, with the inferred task leaving its list when the reading
        says so in random order (arranged order does it already)."""
        chosen = super().think(view)
        if self.reading.update and not self.world.arranged and self.inferred in self.todo:
            self.todo.remove(self.inferred)
        return chosen

    def _infer(self, view: View) -> str | None:
        """The candidate nearest the person (ties by the order in arranged order, else by
        name) that is closer than the threshold, and closer than a step ago when the
        reading wants the distance shrinking."""
        cells = self.world.layout.objects
        order = self.world.order
        if self.world.arranged and self.reading.candidates == "next":
            candidates = [t for t in order if t in self.todo][:1]
        else:
            candidates = list(self.todo)
        near = []
        for task in candidates:
            now = self.distance(view.person_cell, cells[task])
            before = self.distance(view.person_previous_cell, cells[task])
            if now < self.reading.threshold and (not self.reading.shrinking or now < before):
                rank = order.index(task) if self.world.arranged else 0
                near.append((now, rank, task))
        self.heading = set()
        return min(near)[2] if near else None


def simulate_reading(
    reading: Reading,
    layout: str | Layout,
    episodes: int,
    seed: int,
) -> pd.DataFrame:
    """Distance's episodes under one reading on a layout (a shipped one's name, or a
    placement as that layout), with the reproduction's seeds for Distance in that order."""
    layout = layout if isinstance(layout, Layout) else layouts.load(layout)
    name = layout.name
    behaviours = learn_behaviours(layout)  # memoised: once per layout, not per reading
    config = SimulationConfig(
        team="distance",
        order=reading.order,
        episodes=episodes,
        seed=configuration_seed(seed, Configuration(name, reading.order, "distance")),
    )
    mates = teams.make(config, behaviours, None)
    mates = [ReadingRobot(reading) if isinstance(m, DistanceRobot) else m for m in mates]
    rows = []
    for episode in range(episodes):
        world, start, play = episode_setup(layout, behaviours, config, episode)
        ran = run_episode(
            world, mates, start, play, config.collision_cost, None, (config.seed, episode)
        )
        for row in ran:
            row.update(episode=episode, start=start, order_of_tasks=",".join(world.order))
        rows += ran
    frame = episode_frame(rows)
    frame["layout"] = name
    frame["team"] = "distance"
    frame["belief"] = ""
    frame["order"] = reading.order
    frame["collision_cost"] = config.collision_cost
    frame["seed"] = config.seed
    return frame


def score(
    episodes: int, seed: int, progress: bool = True, only: list[Reading] | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The summary of every reading (or of ``only``; one row per reading: cells within
    2 SE on Sample and off Sample, the largest |z| on Sample, the mean collisions off
    Sample) and their cells (one row per reading and cell)."""
    tables = load_dissertation_tables()
    cell_frames, rows = [], []
    all_readings = list(readings()) if only is None else only
    for number, reading in enumerate(all_readings, 1):
        frames = [simulate_reading(reading, name, episodes, seed) for name in LAYOUTS]
        cells = fidelity_cells(pd.concat(frames, ignore_index=True), tables)
        cells = cells[cells["team"] == "distance"].assign(
            reading=reading.text(), ours_rule=reading.ours
        )
        cell_frames.append(cells)
        inside = cells["z"].abs() <= WITHIN
        on_sample = cells["layout"] == "sample"
        rows.append(
            dict(
                **asdict(reading),
                episodes=episodes,
                reading=reading.text(),
                ours_rule=reading.ours,
                sample_within=int((inside & on_sample).sum()),
                sample_cells=int(on_sample.sum()),
                sample_max_z=float(cells.loc[on_sample, "z"].abs().max()),
                off_within=int((inside & ~on_sample).sum()),
                off_cells=int((~on_sample).sum()),
                off_collisions=float(
                    cells.loc[~on_sample & (cells["metric"] == "collisions"), "ours"].mean()
                ),
            )
        )
        if progress:
            print(f"[{number}/{len(all_readings)}] {reading.order}: {reading.text()}", flush=True)
    return pd.DataFrame(rows), pd.concat(cell_frames, ignore_index=True)


def markdown(
    summary: pd.DataFrame, theirs_collisions: dict[str, float], args: argparse.Namespace
) -> str:
    """Per order, the readings ranked by the cells they put within 2 SE off Sample."""
    lines = [
        "# Readings of the Distance rule against the dissertation's Distance cells",
        "",
        f"{args.episodes} episodes per configuration, the reproduction's seeds (seed {args.seed}); "
        "cells: robot thinking, total time and collisions; z from both sides' σ.",
        "",
    ]
    for order, part in summary.groupby("order", sort=False):
        lines += [
            f"## {order} order",
            "",
            f"The dissertation's mean collisions off Sample: {theirs_collisions[order]:.2f}.",
            "",
            "| reading | Sample within 2 SE | Sample max abs z | off Sample within 2 SE | "
            "mean collisions off Sample |",
            "|---|---:|---:|---:|---:|",
        ]
        ranked = part.sort_values(["sample_within", "off_within"], ascending=False)
        for row in ranked.itertuples(index=False):
            mark = " (the reproduction's)" if row.ours_rule else ""
            lines.append(
                f"| {row.reading}{mark} | {row.sample_within} of {row.sample_cells} | "
                f"{row.sample_max_z:.2f} | {row.off_within} of {row.off_cells} | "
                f"{row.off_collisions:.2f} |"
            )
        lines.append("")
    return "\n".join(lines)


def over_placements(
    chosen: list[Reading], count: int, episodes: int, seed: int, progress: bool = True
) -> pd.DataFrame:
    """The cells of the ``chosen`` readings on the first ``count`` placements of each
    layout off Sample that `bound_teams.draw_fitting` draws (the same stream, so the
    same placements as its runs): one row per reading, layout, placement and cell."""
    tables = load_dissertation_tables()
    frames = []
    for name in OFF_SAMPLE:
        rng = np.random.default_rng([seed, *name.encode()])
        placements, _ = draw_fitting(name, count, tables, rng)
        for number, placement in enumerate(placements, 1):
            layout = placement.layout(name)
            for reading in chosen:
                frame = simulate_reading(reading, layout, episodes, seed)
                cells = fidelity_cells(frame, tables)
                frames.append(
                    cells[cells["team"] == "distance"].assign(
                        reading=reading.text(), placement=placement.text()
                    )
                )
            if progress and number % 10 == 0:
                print(f"{name}: {number} of {len(placements)} placements", flush=True)
    return pd.concat(frames, ignore_index=True)


def placed_summary(per_placement: pd.DataFrame, episodes: int) -> pd.DataFrame:
    """Per reading and layout: the drawn placement that brings most of the reading's
    cells within 2 SE (ties by the smaller sum of z², then the earlier draw), with its
    count and collisions, and the placement where the reading collides most (so that a
    reader can rerun either)."""
    keys = ["reading", "order", "layout", "placement"]
    scored = per_placement.assign(
        inside=per_placement["z"].abs() <= WITHIN, z2=per_placement["z"] ** 2
    )
    per = scored.groupby(keys, sort=False)[["inside", "z2"]].sum()
    collided = scored[scored["metric"] == "collisions"].set_index(keys)["ours"]
    per["collisions"] = collided.reindex(per.index)
    rows = []
    for (reading, order, layout), part in per.groupby(keys[:3], sort=False):
        part = part.reset_index()
        best = part.sort_values(["inside", "z2"], ascending=[False, True], kind="stable").iloc[0]
        most = part.loc[part["collisions"].idxmax()]
        rows.append(
            dict(
                order=order,
                reading=reading,
                layout=layout,
                episodes=episodes,
                placements=len(part),
                best_placement=best["placement"],
                best_within=int(best["inside"]),
                best_collisions=float(best["collisions"]),
                most_placement=most["placement"],
                most_collisions=float(most["collisions"]),
            )
        )
    return pd.DataFrame(rows)


def placed_cells(per_placement: pd.DataFrame) -> pd.DataFrame:
    """Per cell off Sample, over every reading run and every placement: how many of those
    runs bring it within 2 SE, and our range against the dissertation's value."""
    scored = per_placement.assign(inside=per_placement["z"].abs() <= WITHIN)
    return (
        scored.groupby(["order", "table", "layout", "metric"], sort=False)
        .agg(
            within=("inside", "sum"),
            runs=("inside", "size"),
            low=("ours", "min"),
            high=("ours", "max"),
            theirs=("theirs", "first"),
        )
        .reset_index()
    )


def main() -> None:
    """Score every reading; write the summary, the cells and the markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=20, help="episodes per configuration")
    parser.add_argument("--seed", type=int, default=0, help="the reproduction's seed")
    parser.add_argument("--out", type=Path, default=Path("distance-readings"), help="output folder")
    parser.add_argument(
        "--ship", action="store_true", help=f"also write {SHIPPED.name} for the report"
    )
    parser.add_argument(
        "--placements",
        type=int,
        default=0,
        help="instead: run the readings the shipped file says keep Sample's cells on this "
        "many drawn placements per layout off Sample (--ship: into "
        f"{SHIPPED_PLACED.name})",
    )
    args = parser.parse_args()
    if args.placements:
        run_placements(args)
        return
    summary, cells = score(args.episodes, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    off = cells[(cells["layout"] != "sample") & (cells["metric"] == "collisions")]
    theirs = off.groupby("order")["theirs"].mean().to_dict()
    write_text(args.out / "readings.csv", summary.to_csv(index=False))
    write_text(args.out / "cells.csv", cells.to_csv(index=False))
    write_text(args.out / "readings.md", markdown(summary, theirs, args))
    if args.ship:
        what = "Distance's cells under every reading of its rule, on the shipped layouts"
        ship(SHIPPED, what, summary, f"--episodes {args.episodes} --seed {args.seed}")
    print(f"wrote {args.out}/readings.md")


def ship(path: Path, what: str, frame: pd.DataFrame, command: str) -> None:
    """Write a file the report reads: a header line saying what it holds and the command
    that wrote it, then the table (numbers to 6 significant digits)."""
    header = f"# {what}: scripts/distance_readings.py {command}\n"
    write_text(path, header + frame.to_csv(index=False, float_format="%.6g"))


def run_placements(args: argparse.Namespace) -> None:
    """The readings that keep Sample's cells within 2 SE (by the shipped file), on the
    drawn placements of each layout off Sample."""
    shipped = load_distance_readings()
    keeping = set(shipped.loc[shipped["sample_within"] == shipped["sample_cells"], "reading"])
    chosen = [r for r in readings() if r.text() in keeping]
    per_placement = over_placements(chosen, args.placements, args.episodes, args.seed)
    summary = placed_summary(per_placement, args.episodes)
    args.out.mkdir(parents=True, exist_ok=True)
    write_text(args.out / "placements.csv", per_placement.to_csv(index=False))
    write_text(args.out / "placed.csv", summary.to_csv(index=False))
    cells = placed_cells(per_placement)
    write_text(args.out / "placed_cells.csv", cells.to_csv(index=False))
    if args.ship:
        command = f"--placements {args.placements} --episodes {args.episodes} --seed {args.seed}"
        what = (
            "Distance's cells off Sample over the readings that keep Sample's cells and "
            f"{args.placements} drawn placements per layout"
        )
        ship(SHIPPED_CELLS, what, cells, command)
        what = (
            "The readings of the Distance rule that keep Sample's cells, on drawn placements "
            "of each layout off Sample (per reading and layout, the best placement and the "
            "one that collides most)"
        )
        ship(SHIPPED_PLACED, what, summary, command)
    totals = summary.groupby(["order", "reading"], sort=False).agg(
        within=("best_within", "sum"), most_collisions=("most_collisions", "mean")
    )
    print(totals.sort_values("within", ascending=False).to_string())


if __name__ == "__main__":
    main()
