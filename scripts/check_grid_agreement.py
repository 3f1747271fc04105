"""Do the grid method and exact incprune agree where the robots act? A table per model.

The reproduction solves a model exactly only while that is cheap (`Planner`), and by the
grid method, backing up at every belief a robot can start from and every belief reachable
from them, otherwise. This measures what that choice can change: for the costliest exact
solves of a results folder (its `solver.csv` and model files), it solves the grid policy,
closes the run-time beliefs under every action and observation up to the horizon, and
compares the two policies' values and actions at every belief of that closure (an action
as the robots choose it, `AlphaVectorPolicy.action`, ties by the lowest action).

    .venv/bin/python scripts/check_grid_agreement.py RESULTS [--models 40] [--layouts ...]
"""

from __future__ import annotations

import argparse
import resource
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import Planner
from atepomdp.experiment.reproduction import model_spec
from atepomdp.experiment.solving import build
from atepomdp.formats.alpha import read_alpha
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.policy import AlphaVectorPolicy


def closure(model: AteModel) -> np.ndarray:
    """The run-time beliefs and every belief reachable from them within the horizon."""
    updater = DiscreteUpdater(model.pomdp)
    pomdp = model.pomdp
    seen: dict[bytes, np.ndarray] = {}
    frontier = list(runtime_beliefs(model))
    for _ in range(model.horizon + 1):
        following = []
        for b in frontier:
            key = np.round(b, 12).tobytes()
            if key in seen:
                continue
            seen[key] = b
            for a in range(pomdp.n_actions):
                for z in range(pomdp.n_observations):
                    if updater.probability(b, a, z) > 1e-12:
                        following.append(updater.update(b, a, z))
        frontier = following
    return np.array(list(seen.values()))


def cpu() -> float:
    """CPU seconds of this process and its finished children (the solver runs)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a results folder of `atepomdp reproduce`")
    parser.add_argument("--models", type=int, default=40, help="how many, costliest first")
    parser.add_argument("--layouts", default="", help="only these layouts (comma list)")
    args = parser.parse_args()
    table_path = args.results / "solver.csv"
    if not table_path.is_file():
        sys.exit(f"{table_path}: no solver table (run `atepomdp reproduce --out` first)")
    table = pd.read_csv(table_path)
    exact = table[table["method"] == "incprune"]
    if args.layouts:
        exact = exact[exact["layout"].isin(args.layouts.split(","))]
    chosen = exact.sort_values("seconds", ascending=False).head(args.models)
    planner = Planner()
    beliefs_total = differences_total = 0
    worst = 0.0
    print("| model | exact s | grid CPU s | beliefs | actions differing | max value difference |")
    print("|---|---|---|---|---|---|")
    for row in chosen.to_dict("records"):
        model = build(model_spec(row))
        names = model.pomdp.actions
        alpha = read_alpha(args.results / "models" / str(row["layout"]) / f"{row['model']}.alpha")
        exact_policy = AlphaVectorPolicy.from_alpha(alpha, names)
        began = cpu()
        grid_policy = planner.run(model, "grid").policy
        grid_seconds = cpu() - began
        beliefs = closure(model)
        differing = int(np.sum(exact_policy.action(beliefs) != grid_policy.action(beliefs)))
        gap = float(np.max(np.abs(exact_policy.value(beliefs) - grid_policy.value(beliefs))))
        beliefs_total += len(beliefs)
        differences_total += differing
        worst = max(worst, gap)
        print(
            f"| {row['model']} | {row['seconds']:.2f} | {grid_seconds:.2f} | {len(beliefs)} | "
            f"{differing} | {gap:.1e} |",
            flush=True,
        )
    print(
        f"\n{len(chosen)} models, {beliefs_total} beliefs: {differences_total} actions differ, "
        f"values differ by at most {worst:.1e}"
    )


if __name__ == "__main__":
    main()
