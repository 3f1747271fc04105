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

Run:  .venv/bin/python scripts/distance_readings.py [--episodes 20] [--seed 0]
      [--out distance-readings] [--ship]
It writes OUT/readings.csv (one row per reading, order and layout group) and
OUT/readings.md; ``--ship`` also writes the file the report reads
(atepomdp/data/distance_readings.csv).
"""

from __future__ import annotations

import argparse
import itertools
import math
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

from atepomdp import layouts
from atepomdp._io import write_text
from atepomdp.behaviours import learn_behaviours
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.gridworld import Cell
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.fidelity import WITHIN, fidelity_cells
from atepomdp.simulation import teams
from atepomdp.simulation.loop import SimulationConfig, episode_setup, run_episode
from atepomdp.simulation.metrics import episode_frame
from atepomdp.simulation.robots import DistanceRobot
from atepomdp.simulation.world import View

LAYOUTS = ("sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7")
SHIPPED = Path(__file__).resolve().parents[1] / "atepomdp" / "data" / "distance_readings.csv"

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


def simulate_reading(reading: Reading, name: str, episodes: int, seed: int) -> pd.DataFrame:
    """Distance's episodes under one reading on a shipped layout, with the reproduction's
    seeds for Distance in that order."""
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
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


def main() -> None:
    """Score every reading; write the summary, the cells and the markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=20, help="episodes per configuration")
    parser.add_argument("--seed", type=int, default=0, help="the reproduction's seed")
    parser.add_argument("--out", type=Path, default=Path("distance-readings"), help="output folder")
    parser.add_argument(
        "--ship", action="store_true", help=f"also write {SHIPPED.name} for the report"
    )
    args = parser.parse_args()
    summary, cells = score(args.episodes, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    off = cells[(cells["layout"] != "sample") & (cells["metric"] == "collisions")]
    theirs = off.groupby("order")["theirs"].mean().to_dict()
    write_text(args.out / "readings.csv", summary.to_csv(index=False))
    write_text(args.out / "cells.csv", cells.to_csv(index=False))
    write_text(args.out / "readings.md", markdown(summary, theirs, args))
    if args.ship:
        header = (
            "# Distance's cells under every reading of its rule, on the shipped layouts: "
            f"scripts/distance_readings.py --episodes {args.episodes} --seed {args.seed}\n"
        )
        write_text(SHIPPED, header + summary.to_csv(index=False, float_format="%.6g"))
    print(f"wrote {args.out}/readings.md")


if __name__ == "__main__":
    main()
