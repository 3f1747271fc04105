"""Measure exact incprune on every model of the reproduction: the planner's rule against the truth.

`gather` runs exact incremental pruning on each model `reproduce` solves (no cache, one at
a time) under a generous time limit (`--factor` times the model's budget) and writes one
row per finished epoch: the model's sizes, the epoch's vector count and seconds, and how
the run ended. `evaluate` reads such a file and reports

- the cost per unit of counted work (`atepomdp.ate.planning.epoch_work`): the median of
  CPU seconds / work over the epochs that took long enough to time, the constant
  `SECONDS_PER_WORK` is set from (the median: a solve stopped for the grid costs the
  grid's fraction of a second and changes no value or action where the robots act, one
  let run past its budget costs its whole solve; CPU, not wall time: the machine is
  shared, and its load stretches wall time; an epoch's CPU time is its share of the
  run's wall time, of the run's CPU time);
- per model, what the planner's rule decides from the epochs (`ExactForecast`) against
  whether the full run finished within the budget: a miss is a model predicted to finish
  that did not, or predicted not to finish that did (the second kind cannot be seen in
  `reproduce`, which stops such runs).

    .venv/bin/python scripts/calibrate_planning.py gather epochs.csv [--factor 3] [--layouts ...]
    .venv/bin/python scripts/calibrate_planning.py evaluate epochs.csv [--seconds-per-work X]
"""

from __future__ import annotations

import argparse
import resource
import sys
from pathlib import Path

import pandas as pd

from atepomdp import layouts
from atepomdp.ate.planning import FULL_EXACT_BUDGET_SECONDS, FULL_EXACT_MAX_STATES, Planner
from atepomdp.errors import SolverError, SolverTimeLimit
from atepomdp.experiment.reproduction import Plan, configurations
from atepomdp.experiment.solving import build, configuration_models
from atepomdp.solver.pomdpsolve import PomdpSolve
from atepomdp.solver.process import EpochStat

# epochs of less CPU than this are mostly timer resolution and process overhead: not fitted
MIN_TIMED_SECONDS = 0.05
#: the percentile of CPU seconds / work the constant is set from
PERCENTILE = 0.5


def gather(out: Path, factor: float, names: tuple[str, ...]) -> None:
    """Run every model's exact solve under factor x its budget; one row per epoch."""
    base, _ = configurations(Plan(out=Path("."), layouts=names))
    planner = Planner()
    rows = []
    entries = configuration_models(base)
    for i, (entry, _) in enumerate(entries):
        model = build(entry)
        budget = planner.exact_budget(model)
        if budget is None:  # a full model too large to be tried
            continue
        seen: list[EpochStat] = []
        solver = PomdpSolve(
            method="incprune",
            horizon=model.horizon,
            cache=None,
            controller=False,
            time_limit=factor * budget,
        )
        ended = "finished"
        used = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            solution = solver.solve(model.pomdp, progress=seen.append, keep_time_limited=False)
            wall = solution.wall_time
        except SolverTimeLimit as exc:
            ended, wall = "time limit", exc.wall_time
        except SolverError as exc:
            ended, wall = f"failed: {str(exc).splitlines()[0]}", float("nan")
        now = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (now.ru_utime + now.ru_stime) - (used.ru_utime + used.ru_stime)
        pomdp = model.pomdp
        previous = 1
        for stat in seen:
            rows.append(
                dict(
                    model=entry.name,
                    layout=entry.layout,
                    full=model.full,
                    states=pomdp.n_states,
                    actions=len(pomdp.actions),
                    observations=pomdp.n_observations,
                    horizon=model.horizon,
                    budget=budget,
                    epoch=stat.epoch,
                    previous=previous,
                    vectors=stat.vectors,
                    seconds=stat.seconds,
                    error=stat.error,
                    ended=ended,
                    wall=wall,
                    cpu=cpu,
                )
            )
            previous = stat.vectors
        if not seen:
            rows.append(dict(model=entry.name, layout=entry.layout, full=model.full, ended=ended))
        print(
            f"{i + 1}/{len(entries)} {entry.name}: {ended}, {wall:.2f} s, {cpu:.2f} s CPU",
            flush=True,
        )
        pd.DataFrame(rows).to_csv(out, index=False)


def evaluate(path: Path, seconds_per_work: float | None) -> None:
    """The fitted constant, and the rule's decisions and misses on the measured runs."""
    from atepomdp.ate.planning import SECONDS_PER_WORK, ExactForecast, epoch_work

    epochs = pd.read_csv(path)
    epochs = epochs[epochs["vectors"].notna()].copy()
    # the full models of more than FULL_EXACT_MAX_STATES are never tried
    planner = Planner()
    tried = ~(epochs["full"] & (epochs["states"] > FULL_EXACT_MAX_STATES))
    epochs = epochs[tried].copy()
    # an epoch's CPU time: its share of the run's wall time, of the run's CPU time
    wall = epochs.groupby("model")["seconds"].transform("sum")
    wall = wall.where(epochs["ended"] != "finished", epochs["wall"])
    epochs["cpu_epoch"] = epochs["seconds"] * epochs["cpu"] / wall
    epochs["work"] = [
        epoch_work(int(s), int(a), int(v))
        for s, a, v in zip(epochs.states, epochs.actions, epochs.vectors, strict=True)
    ]
    timed = epochs[epochs["cpu_epoch"] >= MIN_TIMED_SECONDS]
    ratio = timed["cpu_epoch"] / timed["work"]
    fitted = float(ratio.quantile(PERCENTILE))
    print(f"{epochs['model'].nunique()} models tried exactly, {len(epochs)} epochs")
    print(
        f"CPU seconds per unit of work over the {len(timed)} epochs of at least "
        f"{MIN_TIMED_SECONDS} s CPU: {PERCENTILE:.0%} percentile {fitted:.3e}, quartiles "
        f"{ratio.quantile(0.25):.3e} .. {ratio.quantile(0.75):.3e}"
    )
    constant = SECONDS_PER_WORK if seconds_per_work is None else seconds_per_work
    print(f"the rule uses {constant:.3e}\n")
    rows = []
    for name, run in epochs.groupby("model", sort=False):
        first = run.iloc[0]
        budget = planner.budget
        if first.full:
            budget = min(budget, FULL_EXACT_BUDGET_SECONDS)
        forecast = ExactForecast(
            int(first.states), int(first.actions), int(first.horizon), budget, constant
        )
        stopped = None
        for stat in run.itertuples():
            forecast.add(int(stat.vectors), final=getattr(stat, "error", None) == 0.0)
            if forecast.overruns:
                stopped = int(stat.epoch)
                break
        fits = first.ended == "finished" and float(first.cpu) <= budget
        cpu = run["cpu_epoch"].to_numpy()
        if stopped is None:
            miss = "" if fits else "forecast to fit, did not"
            spent = float(first.cpu)
        else:
            miss = "forecast not to fit, did" if fits else ""
            spent = float(cpu[:stopped].sum())
        rows.append(
            dict(
                model=name,
                states=int(first.states),
                budget=budget,
                decision="grid" if stopped is not None else "exact",
                stopped_after=stopped,
                predicted=round(forecast.predicted_seconds, 2),
                cpu=round(float(first.cpu), 2),
                ended=str(first.ended)[:40],
                spent=spent,
                miss=miss,
            )
        )
    table = pd.DataFrame(rows)
    exact = table[table["decision"] == "exact"]
    print(table.groupby(["decision", "ended"]).size().to_string())
    print(
        f"\nCPU of the exact solves the rule lets finish: {exact['cpu'].sum():.1f} s; "
        f"of the runs it stops, before it stops them: "
        f"{table.loc[table['decision'] == 'grid', 'spent'].sum():.1f} s"
    )
    timed_exact = exact[exact["cpu"] >= 0.3]
    print(
        "forecast / CPU of the exact solves of at least 0.3 s: quartiles "
        + " / ".join(
            f"{q:.2f}"
            for q in (timed_exact["predicted"] / timed_exact["cpu"]).quantile([0.25, 0.5, 0.75])
        )
    )
    misses = table[table["miss"] != ""]
    print(f"\n{len(misses)} misses of {len(table)} models:")
    if not misses.empty:
        print(misses.drop(columns="spent").to_string(index=False))


def main() -> None:
    """Parse the command line and run."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("gather", help="run the exact solves, one row per epoch")
    run.add_argument("out", type=Path)
    run.add_argument("--factor", type=float, default=3.0, help="time limit / budget")
    run.add_argument("--layouts", default=",".join(layouts.CHAPTER_4))
    check = sub.add_parser("evaluate", help="the constant, the decisions and the misses")
    check.add_argument("epochs", type=Path)
    check.add_argument("--seconds-per-work", type=float, default=None)
    args = parser.parse_args()
    if args.command == "gather":
        gather(args.out, args.factor, tuple(args.layouts.split(",")))
    else:
        evaluate(args.epochs, args.seconds_per_work)
    sys.exit(0)


if __name__ == "__main__":
    main()
