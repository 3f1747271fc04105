"""Size and solve time of the full single ATE-POMDP and of location observations
against the per-perspective models, on every layout (D variant unless --variant S).

Per layout, four model sets: the per-perspective models (sizes summed, largest |Z|), the
same with location observations, the full model, and the full model with location
observations. For each: states, observations, non-zeros of T, O and R, the .POMDP file's
bytes, the grid (search) method seeded with the run-time beliefs `reproduce` uses (the
simulation's `runtime_beliefs` / `runtime_beliefs`: b_full and every b_partial(k)
for every set of remaining tasks and, for the full model, every set of perspectives the
person can stand in), and exact incprune within a time limit ("did not finish in N s"
otherwise). Times of a per-perspective set are summed. Prints a Markdown table.

    .venv/bin/python scripts/bench_full_models.py [--time-limit 10] [--grid-time-limit 120]
        [--layout sample ...] [--no-exact]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass

import numpy as np

from atepomdp import layouts
from atepomdp.ate import AteModel, build_ate_model, build_full_ate_model
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.behaviours import Behaviours, learn_behaviours
from atepomdp.errors import AtepomdpError, SolverError
from atepomdp.formats import format_pomdp
from atepomdp.solver.pomdpsolve import PomdpSolve

COLUMNS = (
    "layout",
    "models",
    "states",
    "obs.",
    "nnz T/O/R",
    "bytes",
    "seeds",
    "grid s",
    "incprune s",
)


def seeds(model: AteModel | AteModel) -> np.ndarray:
    """The run-time beliefs `reproduce` seeds the grid with (the simulation's own:
    `runtime_beliefs`, `runtime_beliefs`), so the times are the reproduction's."""
    return runtime_beliefs(model)


@dataclass(frozen=True)
class Timing:
    """Seconds of a solve (or a set of solves), or the reason it has none."""

    seconds: float | None
    reason: str = ""

    def __add__(self, other: Timing) -> Timing:
        """Times of a set of models add up; the first reason wins."""
        if self.seconds is None:
            return self
        if other.seconds is None:
            return other
        return Timing(self.seconds + other.seconds)

    def __str__(self) -> str:
        return self.reason if self.seconds is None else f"{self.seconds:.2f}"


def timed(model: AteModel | AteModel, method: str, limit: float, beliefs=None) -> Timing:
    """One solve at horizon longest + 2: its wall seconds, or why it has none (the time
    limit, a kill at it, or the solver's own failure such as memory; printed to stderr)."""
    options: dict = {"horizon": model.horizon, "time_limit": limit, "controller": False}
    if beliefs is not None:
        options.update(fg_beliefs=beliefs, fg_points=max(10000, 50 * len(beliefs)))
    started = time.perf_counter()
    try:
        solution = PomdpSolve(method, **options).solve(model.pomdp)
    except SolverError as exc:
        message = str(exc).splitlines()[0]
        print(f"{method}: {message}", file=sys.stderr)
        if "time limit" in message:
            return Timing(None, f"did not finish in {limit:g} s")
        return Timing(None, "failed: " + message.rsplit(": ", 1)[-1])
    if solution.time_limited:
        return Timing(None, f"did not finish in {limit:g} s")
    return Timing(time.perf_counter() - started)


def measure(name: str, label: str, models: list, args: argparse.Namespace) -> dict[str, str]:
    """One table row for a set of models."""
    pomdps = [m.pomdp for m in models]
    nnz = [sum(int(np.count_nonzero(getattr(p, a))) for p in pomdps) for a in ("T", "O", "R")]
    beliefs = [seeds(m) for m in models]
    grid = Timing(0.0)
    for m, b in zip(models, beliefs, strict=True):
        grid = grid + timed(m, "grid", args.grid_time_limit, b)
    row = {
        "layout": name,
        "models": label,
        "states": str(sum(p.n_states for p in pomdps)),
        "obs.": str(max(p.n_observations for p in pomdps)),
        "nnz T/O/R": "/".join(map(str, nnz)),
        "bytes": str(sum(len(format_pomdp(p).encode()) for p in pomdps)),
        "seeds": str(sum(len(b) for b in beliefs)),
        "grid s": str(grid),
        "incprune s": "-",
    }
    if not args.no_exact:
        exact = Timing(0.0)
        for m in models:  # stop a set at its first unfinished model
            exact = exact + timed(m, "incprune", args.time_limit)
            if exact.seconds is None:
                break
        row["incprune s"] = str(exact)
    print(" | ".join(row.values()), file=sys.stderr, flush=True)
    return row


def rows_of(name: str, args: argparse.Namespace) -> list[dict[str, str]]:
    """The four model sets of one layout."""
    layout = layouts.load(name)
    behaviours: Behaviours = learn_behaviours(layout)
    rows = []
    for location in (False, True):
        per = [
            build_ate_model(behaviours, p, "D", location_observations=location)
            for p in layout.perspectives()
        ]
        suffix = " + location" if location else ""
        rows.append(measure(name, f"{len(per)} per perspective{suffix}", per, args))
    for location in (False, True):
        one = build_full_ate_model(behaviours, "D", location_observations=location)
        suffix = " + location" if location else ""
        rows.append(measure(name, f"full{suffix}", [one], args))
    return rows


def main() -> None:
    """Measure the chosen layouts and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--layout", action="append", choices=layouts.names())
    parser.add_argument("--time-limit", type=float, default=10.0, help="incprune, s per model")
    parser.add_argument("--grid-time-limit", type=float, default=120.0, help="grid, s per model")
    parser.add_argument("--no-exact", action="store_true", help="skip incprune")
    args = parser.parse_args()
    rows = []
    try:
        for name in args.layout or layouts.names():
            rows += rows_of(name, args)
    except AtepomdpError as exc:
        raise SystemExit(f"error: {exc}") from None
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for row in rows:
        print("| " + " | ".join(row[c] for c in COLUMNS) + " |")


if __name__ == "__main__":
    main()
