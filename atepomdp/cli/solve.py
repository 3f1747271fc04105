"""`atepomdp solve FILE.POMDP`: run pomdp-solve on a file and write PREFIX.alpha / PREFIX.pg.

Prints the number of vectors, the value and best action at the file's start belief, the
epochs and the time; on a terminal, one progress line per epoch while it runs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from atepomdp.cli.options import pomdp_solve_option
from atepomdp.solver.binary import METHODS
from atepomdp.solver.options import FG_TYPES, STOP_CRITERIA
from atepomdp.solver.pomdpsolve import PomdpSolve, check_output_prefix
from atepomdp.solver.process import EpochStat


def _default_prefix(path: Path) -> Path:
    """FILE.POMDP -> FILE (beside the input), as pomdp-solve does without its -<pid>."""
    return path.with_suffix("") if path.suffix else path


@click.command("solve")
@click.argument("file", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--method",
    type=click.Choice(METHODS),
    default="incprune",
    show_default=True,
    help="Value iteration method (those the vendored solver implements).",
)
@click.option(
    "--horizon",
    type=click.IntRange(min=1),
    default=None,
    help="Epochs to run (default: until the value function stops changing).",
)
@click.option(
    "--out",
    "prefix",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Output prefix for PREFIX.alpha / PREFIX.pg (default: FILE without its extension).",
)
@pomdp_solve_option
@click.option(
    "--time-limit",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Seconds; the last finished epoch's solution is kept.",
)
@click.option(
    "--discount", type=click.FloatRange(0, 1), default=None, help="Override the file's discount."
)
@click.option(
    "--stop-criteria",
    type=click.Choice(STOP_CRITERIA),
    default=None,
    help="pomdp-solve's stopping rule (default: weak).",
)
@click.option(
    "--stop-delta",
    type=click.FloatRange(min=0),
    default=None,
    help="pomdp-solve's stopping tolerance (default: 1e-9).",
)
@click.option(
    "--fg-type", type=click.Choice(FG_TYPES), default=None, help="Grid points for --method grid."
)
@click.option(
    "--fg-points", type=click.IntRange(min=1), default=None, help="Maximum number of grid points."
)
@click.option(
    "--cache/--no-cache",
    default=False,
    show_default=True,
    help="Reuse a solution solved before with the same file, options and binary "
    "($ATEPOMDP_CACHE, else ~/.cache/atepomdp).",
)
@click.pass_context
def command(
    ctx: click.Context,
    file: Path,
    method: str,
    horizon: int | None,
    prefix: Path | None,
    binary: str | None,
    time_limit: float | None,
    discount: float | None,
    stop_criteria: str | None,
    stop_delta: float | None,
    fg_type: str | None,
    fg_points: int | None,
    cache: bool,
) -> None:
    """Solve FILE.POMDP with pomdp-solve and write PREFIX.alpha and PREFIX.pg."""
    from atepomdp.formats import read_pomdp

    verbosity = (ctx.obj or {}).get("verbosity", 0)
    solver = PomdpSolve(
        method,
        horizon=horizon,
        binary=binary,
        cache=cache or None,
        time_limit=time_limit,
        discount=discount,
        stop_criteria=stop_criteria,
        stop_delta=stop_delta,
        fg_type=fg_type,
        fg_points=fg_points,
    )
    target = prefix if prefix is not None else _default_prefix(file)
    check_output_prefix(target)  # before the solve, which may take long
    model = read_pomdp(file)
    show_progress = verbosity >= 0 and sys.stderr.isatty()

    def progress(stat: EpochStat) -> None:
        """One line per finished epoch (terminal only)."""
        click.echo(f"epoch {stat.epoch}: {stat.vectors} vectors in {stat.seconds:.2f} s", err=True)

    solution = solver.solve(file, progress=progress if show_progress else None)
    written = solution.write(target)
    policy = solution.policy
    start = model.start
    epochs = solution.epochs[-1].epoch if solution.epochs else 0
    if solution.time_limited:
        how = "stopped by the time limit"
    elif solution.converged:
        how = "converged"
    else:
        how = "reached the horizon"
    click.echo(f"vectors: {len(policy)}")
    click.echo(f"value at the start belief: {policy.value(start):.10g}")
    click.echo(f"best action at the start belief: {policy.action_name(start)}")
    click.echo(f"epochs: {epochs} ({how})")
    click.echo(f"time: {solution.wall_time:.2f} s" + (" (cached)" if solution.cached else ""))
    if verbosity >= 0:
        click.echo("wrote " + ", ".join(str(p) for p in written))
    if verbosity >= 1:
        click.echo(f"binary: {solution.binary}")
