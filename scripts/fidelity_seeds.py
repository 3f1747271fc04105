"""How much the fidelity headline owes to one seed, and how much to the layouts.

The report's headline counts the cells within 2 SE of the dissertation's with 20 episodes
per configuration and one seed: a draw, not a fixed number. This script counts them over
several seeds, per layout, for the shipped layouts, and, with ``--draws OUT``, for the
placements of scripts/bound_teams.py's run under OUT that brought the most of their
robot cells within 2 SE there (``--top`` per layout; that run draws them without the
text's hints, so each is marked with whether it keeps them). A placement picked for its count in
one run is partly picked for that run's noise; on fresh seeds it shows what it gives.
With ``--ship`` the counts go to atepomdp/data/fidelity_seeds.csv, from which the report
says how far the headline could move with the seed and the placements.

Run:  .venv/bin/python scripts/fidelity_seeds.py [--seeds 0-9] [--layouts ...]
      [--draws team-bounds --top 3] [--jobs 2] [--out fidelity-seeds.md] [--ship]
Each placement and seed simulates every team with the reproduction's episodes and seeds
(ATE models by the grid method, through the solver cache): about 3 s per layout and
seed once the models are solved.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import pandas as pd
from bound_teams import load_runs
from fit_layouts import Placement, keeps_prose, simulate_teams

from atepomdp import layouts
from atepomdp._io import write_text
from atepomdp._lifetime import worker_pool
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.fidelity import WITHIN, fidelity_cells
from atepomdp.simulation import teams

#: the reproduction's episodes per configuration (the dissertation's)
EPISODES = 20

#: the counts the report reads (``--ship``)
SHIPPED = Path(__file__).resolve().parents[1] / "atepomdp" / "data" / "fidelity_seeds.csv"


def parse_seeds(text: str) -> list[int]:
    """Seeds as ``A-B`` (both included) or a comma list."""
    if "-" in text:
        low, high = (int(x) for x in text.split("-", 1))
        return list(range(low, high + 1))
    return [int(x) for x in text.split(",")]


def within_by_seed(
    placement: Placement, name: str, seeds: list[int], tables: pd.DataFrame
) -> list[int]:
    """The fidelity cells of layout ``name`` within 2 SE on ``placement``, per seed."""
    counts = []
    for seed in seeds:

        def seed_of(order: str, team: str, seed: int = seed) -> int:
            """The reproduction's seed of one configuration."""
            return configuration_seed(seed, Configuration(name, order, team))

        frame = simulate_teams(placement, name, teams.names(), EPISODES, seed_of)
        cells = fidelity_cells(frame, tables)
        counts.append(int((cells["z"].abs() <= WITHIN).sum()))
    return counts


def best_drawn(out: Path, name: str, top: int) -> list[tuple[str, int]]:
    """The ``top`` placements of ``name`` under ``out`` (a bound_teams run) with the most
    robot cells within 2 SE there, among those every robot team ran on, with that count."""
    runs, _ = load_runs(out)
    runs = runs[(runs["layout"] == name) & runs["drawn"]]
    runs = runs.assign(inside=runs["z"].abs() <= WITHIN)
    per = runs.groupby("placement").agg(cells=("inside", "size"), inside=("inside", "sum"))
    full = per[per["cells"] == per["cells"].max()].sort_values("inside", ascending=False)
    return [(str(p), int(n)) for p, n in full["inside"].head(top).items()]


def main() -> None:
    """Count the cells within 2 SE per layout and seed; print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", help="A-B or a comma list (default 0-9)")
    parser.add_argument("--layouts", default=",".join(layouts.CHAPTER_4))
    parser.add_argument("--draws", type=Path, help="a scripts/bound_teams.py output folder")
    parser.add_argument("--top", type=int, default=3, help="drawn placements per layout")
    parser.add_argument("--jobs", type=int, default=1, help="placements counted at once")
    parser.add_argument("--out", type=Path, default=Path("fidelity-seeds.md"))
    parser.add_argument(
        "--ship", action="store_true", help="write the counts to atepomdp/data for the report"
    )
    args = parser.parse_args()
    seeds, tables = parse_seeds(args.seeds), load_dissertation_tables()
    began = time.perf_counter()
    rows = []  # (layout, label, placement, shipped)
    for name in args.layouts.split(","):
        shipped = Placement.of(layouts.load(name))
        rows.append((name, f"`{shipped.text()}` (shipped)", shipped, True))
        if args.draws is not None and name != "sample":
            for grid, inside in best_drawn(args.draws, name, args.top):
                label = f"`{grid}` (drawn; {inside} robot cells within there)"
                rows.append((name, label, Placement.from_grid(grid.split("/")), False))
    header = "| layout | placement | " + " | ".join(f"seed {s}" for s in seeds) + " | median |"
    lines = [header, "|---|---|" + "---:|" * (len(seeds) + 1)]
    totals = [0] * len(seeds)
    records = []
    with worker_pool(args.jobs) as pool:
        counted = pool.map(
            within_by_seed,
            [placement for _, _, placement, _ in rows],
            [name for name, _, _, _ in rows],
            [seeds] * len(rows),
            [tables] * len(rows),
        )
        for (name, label, placement, shipped_row), counts in zip(rows, counted, strict=True):
            records += [
                {
                    "layout": name,
                    "placement": placement.text(),
                    "shipped": shipped_row,
                    "keeps_prose": keeps_prose(placement, name),
                    "seed": seed,
                    "within": count,
                }
                for seed, count in zip(seeds, counts, strict=True)
            ]
            if shipped_row:
                totals = [a + b for a, b in zip(totals, counts, strict=True)]
            cells = " | ".join(map(str, counts))
            lines.append(f"| {name} | {label} | {cells} | {statistics.median(counts):g} |")
            print(lines[-1], flush=True)
    lines.append(
        "| all | shipped | "
        + " | ".join(f"**{n}**" for n in totals)
        + f" | **{statistics.median(totals):g}** |"
    )
    text = "\n".join(lines) + "\n"
    write_text(args.out, text)
    if args.ship:
        header = (
            "# Fidelity cells within 2 SE per layout, placement and seed, at the "
            f"reproduction's {EPISODES} episodes:\n"
            f"# scripts/fidelity_seeds.py --seeds {args.seeds} --draws DRAWS --top {args.top} "
            "--ship (DRAWS: a scripts/bound_teams.py run)\n"
        )
        write_text(SHIPPED, header + pd.DataFrame(records).to_csv(index=False))
    print(lines[-1])
    print(f"wrote {args.out} in {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
