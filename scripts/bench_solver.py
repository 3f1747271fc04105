"""Time the solver on the project's ATE models: every layout, every perspective, D variant.

For each model: states, method, horizon, epochs run, vectors, seconds and how the run ended
(converged, horizon, time limit), with a per-solve time limit. With `--reference` it also
solves the reference corpus's ATE files (`ate4x5.POMDP` to convergence, as in
shared/reference/TIMINGS.md, where the original never converges). With `--full` it also
solves each layout's full single model (every perspective's trajectories): by
the grid method seeded with every belief a full robot can start from
(`atepomdp.ate.beliefs.runtime_beliefs`), and by exact incprune within the time limit.
Prints a Markdown table.

    .venv/bin/python scripts/bench_solver.py [--time-limit 60] [--layout sample ...] [--full]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from atepomdp import layouts
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.build import build_ate_model, build_full_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import AtepomdpError
from atepomdp.solver.binary import METHODS
from atepomdp.solver.pomdpsolve import PomdpSolve, Solution

REPO = Path(__file__).resolve().parents[1]
COLUMNS = ("model", "states", "method", "horizon", "epochs", "vectors", "seconds", "ended")


def reference_dir() -> Path:
    """The original pomdp-solve's reference folder: $ATEPOMDP_REFERENCE, else
    ../shared/reference beside the repository."""
    override = os.environ.get("ATEPOMDP_REFERENCE")
    return Path(override) if override else REPO.parent / "shared" / "reference"


def ended(solution: Solution) -> str:
    """How a run stopped, in a word or two."""
    if solution.time_limited:
        return "time limit"
    return "converged" if solution.converged else "horizon"


def row(name: str, states: int, method: str, horizon: int | None, solution: Solution) -> dict:
    """One table row from a finished solve."""
    return {
        "model": name,
        "states": states,
        "method": method,
        "horizon": "-" if horizon is None else horizon,
        "epochs": solution.epochs[-1].epoch if solution.epochs else 0,
        "vectors": len(solution.policy),
        "seconds": f"{solution.wall_time:.2f}",
        "ended": ended(solution),
    }


def failed(
    name: str, states: int, method: str, horizon: int | None, error: Exception, seconds: float
) -> dict:
    """A table row for a solve that raised."""
    return {
        "model": name,
        "states": states,
        "method": method,
        "horizon": "-" if horizon is None else horizon,
        "epochs": "-",
        "vectors": "-",
        "seconds": f"{seconds:.2f}",
        "ended": f"error: {str(error).splitlines()[0]}",
    }


def print_row(values: dict, widths: dict[str, int]) -> None:
    """One Markdown table line, flushed so a long bench shows progress."""
    cells = [str(values[c]).ljust(widths[c]) for c in COLUMNS]
    print("| " + " | ".join(cells) + " |", flush=True)


def solve_one(
    name: str,
    model,
    method: str,
    horizon: int | None,
    args: argparse.Namespace,
    **options,
) -> dict:
    """Solve one model (a TabularPOMDP or a .POMDP path) and return its row."""
    states = model.n_states if hasattr(model, "n_states") else _states_of(model)
    solver = PomdpSolve(
        method,
        horizon=horizon,
        binary=args.pomdp_solve,
        time_limit=args.time_limit,
        controller=False,  # the solve itself, without every epoch's files
        **options,
    )
    start = time.perf_counter()
    try:
        return row(name, states, method, horizon, solver.solve(model))
    except AtepomdpError as exc:
        return failed(name, states, method, horizon, exc, time.perf_counter() - start)


def solve_full(name: str, behaviours, args: argparse.Namespace) -> list[dict]:
    """Rows for a layout's full model: grid seeded with the full robots' beliefs, incprune."""
    model = build_full_ate_model(behaviours, args.variant)
    seeds = runtime_beliefs(model)
    grid = solve_one(
        f"{name}/full ({len(seeds)} seeds)",
        model.pomdp,
        "grid",
        model.horizon,
        args,
        fg_beliefs=seeds,
        fg_points=max(10000, 50 * len(seeds)),
    )
    exact = solve_one(f"{name}/full", model.pomdp, "incprune", model.horizon, args)
    return [grid, exact]


def _states_of(path: Path) -> int:
    """The number of states of a .POMDP file."""
    from atepomdp.formats.pomdp_read import read_pomdp

    return read_pomdp(path).n_states


def main(argv: list[str] | None = None) -> int:
    """Run the bench and print the table; exit 1 if any solve failed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--time-limit", type=float, default=60.0, help="seconds per solve (default 60)"
    )
    parser.add_argument("--method", choices=METHODS, default="incprune")
    parser.add_argument(
        "--layout",
        action="append",
        default=None,
        help="only these layouts (repeatable; default: every layout)",
    )
    parser.add_argument("--variant", choices=("D", "S"), default="D")
    parser.add_argument("--pomdp-solve", default=None, help="the binary (default: vendored)")
    parser.add_argument(
        "--reference",
        action="store_true",
        help="also solve the reference folder's ate4x5 files ($ATEPOMDP_REFERENCE) to convergence",
    )
    parser.add_argument(
        "--full",
        action="store_true",
        help="also solve each layout's full single model (seeded grid, then incprune)",
    )
    args = parser.parse_args(argv)

    widths = {c: len(c) for c in COLUMNS}
    widths.update(model=24, method=8, ended=10)
    print(f"time limit {args.time_limit:g} s per solve; variant {args.variant}")
    print("| " + " | ".join(c.ljust(widths[c]) for c in COLUMNS) + " |")
    print("|" + "|".join("-" * (widths[c] + 2) for c in COLUMNS) + "|", flush=True)
    rows = []
    for name in args.layout or layouts.names():
        layout = layouts.load(name)
        behaviours = learn_behaviours(layout)
        for perspective in layout.perspectives():
            model = build_ate_model(behaviours, perspective, args.variant)
            result = solve_one(
                f"{layout.name}/{perspective}", model.pomdp, args.method, model.horizon, args
            )
            print_row(result, widths)
            rows.append(result)
        if args.full:
            for result in solve_full(layout.name, behaviours, args):
                print_row(result, widths)
                rows.append(result)
    if args.reference:
        problems = reference_dir() / "problems"
        for file in ("ate4x5.POMDP", "ate4x5.d099.POMDP"):
            result = solve_one(f"reference/{file}", problems / file, args.method, None, args)
            print_row(result, widths)
            rows.append(result)
    return 1 if any(str(r["ended"]).startswith("error") for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
