"""What location observations do: per layout, ATE-POMDP (D) under
b_partial and b_full and the full-model ate-d-full, each without and with (move, cell)
observations; prints the table of `atepomdp.simulation.studies.location_study` as Markdown.

    .venv/bin/python scripts/location_study.py [--episodes 20] [--seed 0] [--layout sample ...]
        [--order random|arranged] [--method auto|incprune|grid]

Solves go through the on-disk solution cache ($ATEPOMDP_CACHE); ``solve_s`` is the
solver's wall time when each model was first solved.
"""

from __future__ import annotations

import argparse

import pandas as pd

from atepomdp.simulation.studies import LAYOUTS, location_study

SHOWN = {
    "layout": "layout",
    "team": "team",
    "belief": "belief",
    "location_observations": "loc",
    "indications": "ind.",
    "correct": "correct",
    "wrong": "wrong",
    "observations_per_indication": "obs./ind.",
    "thinking": "thinking",
    "collisions": "coll.",
    "resets": "resets",
    "total_time": "total",
    "models": "models",
    "states": "|S|",
    "observations": "max |Z|",
    "solve_s": "solve s",
}


def markdown(table: pd.DataFrame) -> str:
    """The frame as a Markdown table: floats with two decimals, NaN as N/A."""

    def cell(value: object) -> str:
        """One cell's text."""
        if isinstance(value, float):
            return "N/A" if pd.isna(value) else f"{value:.2f}"
        return str(value)

    lines = ["| " + " | ".join(table.columns) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(False)]
    return "\n".join(lines)


def main() -> None:
    """Run the study and print it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--layout", action="append", choices=LAYOUTS, default=None)
    parser.add_argument("--order", choices=("random", "arranged"), default="random")
    parser.add_argument("--method", choices=("auto", "incprune", "grid"), default="auto")
    args = parser.parse_args()
    frame = location_study(
        args.layout or LAYOUTS,
        episodes=args.episodes,
        seed=args.seed,
        order=args.order,
        method=args.method,
    )
    table = frame[list(SHOWN)].rename(columns=SHOWN)
    table["loc"] = table["loc"].map({False: "no", True: "yes"})
    print(
        f"Location observations: {args.episodes} episodes, seed {args.seed}, "
        f"{args.order} order, method {args.method}\n"
    )
    print(markdown(table))


if __name__ == "__main__":
    main()
