"""Arguments and options shared by several subcommands, defined once."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import click

from atepomdp.ate.planning import AUTO_MAX_STATES, STRATEGIES
from atepomdp.layouts.parser import Layout

if TYPE_CHECKING:
    from atepomdp.pomdp.model import TabularPOMDP
    from atepomdp.pomdp.policy import AlphaVectorPolicy, PolicyGraph


def _load_layout(ctx: click.Context, param: click.Parameter, value: str) -> Layout:
    """A shipped layout's name or a layout file; an unknown name is a usage error."""
    from atepomdp import layouts

    if not Path(value).exists() and value not in layouts.names():
        raise click.BadParameter(
            f"{value!r} is neither a layout file nor a shipped layout "
            f"({', '.join(layouts.names())})"
        )
    return layouts.load(value)


layout_argument = click.argument("layout", callback=_load_layout, metavar="LAYOUT")
"""The LAYOUT argument: the command receives the loaded `Layout`."""

ate_method_option = click.option(
    "--method",
    type=click.Choice(STRATEGIES),
    default="auto",
    show_default=True,
    help="ATE models: incprune (exact), grid (exact at the run-time beliefs, fast), "
    f"auto (incprune up to {AUTO_MAX_STATES} states, else grid).",
)
"""How the robots' ATE models are solved (`atepomdp.ate.planning.STRATEGIES`)."""

pomdp_solve_option = click.option(
    "--pomdp-solve",
    "binary",
    type=click.Path(dir_okay=False),
    default=None,
    help="The pomdp-solve binary (default: $ATEPOMDP_POMDP_SOLVE, else vendored).",
)
"""Another pomdp-solve binary; the command receives it as ``binary``."""


#: the most episodes a command simulates per configuration: a million episodes of the
#: experiment's ~500 configurations is already days of simulation
MAX_EPISODES = 1_000_000


def _jobs(ctx: click.Context, param: click.Parameter, value: int) -> int:
    """--jobs capped at the usable cores (a warning says so)."""
    from atepomdp._lifetime import worker_count

    return worker_count(value, "--jobs")


jobs_option = click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    callback=_jobs,
    help="Worker processes (at most the usable cores: more are reduced, with a warning).",
)
"""How many worker processes; the command receives it capped at the usable cores."""


class FiniteSeconds(click.ParamType):  # type: ignore[type-arg]  # generic from click 8.2
    """A finite number of seconds, at least 0.1 (`inf` and `nan` are refused)."""

    name = "seconds"

    def convert(
        self, value: object, param: click.Parameter | None, ctx: click.Context | None
    ) -> float:
        """The seconds as a float, or a usage error saying what is accepted."""
        try:
            seconds = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number of seconds", param, ctx)
        if not math.isfinite(seconds) or seconds < 0.1:
            self.fail(f"{value!r}: expected finite seconds, at least 0.1", param, ctx)
        return seconds


FINITE_SECONDS = FiniteSeconds()


#: How far (relative to the largest value) a `.pg` may be from its vectors' Bellman equation.
GRAPH_TOLERANCE = 1e-4


def read_solution(
    prefix: Path, model: TabularPOMDP
) -> tuple[AlphaVectorPolicy, PolicyGraph | None, str]:
    """The policy written at PREFIX (`PREFIX.alpha`, and `PREFIX.pg` when there) for
    ``model``: (AlphaVectorPolicy, PolicyGraph or None, why there is no graph or "").

    The graph is kept only when it is closed (each successor is one of its nodes) and fits
    its vectors (`bellman_residual`): the `.pg` of a run stopped at its horizon names the
    previous epoch's vectors.
    """
    import numpy as np

    from atepomdp.errors import AtepomdpError
    from atepomdp.formats.alpha import read_alpha
    from atepomdp.formats.pg import read_pg
    from atepomdp.pomdp.evaluation import bellman_residual
    from atepomdp.pomdp.policy import IMPOSSIBLE, AlphaVectorPolicy, PolicyGraph

    alpha_path = Path(f"{prefix}.alpha")
    if not alpha_path.is_file():
        raise AtepomdpError(f"{alpha_path}: no such file (the solution prefix is {prefix})")
    alpha = read_alpha(alpha_path)
    if alpha.n_states != model.n_states:
        raise AtepomdpError(
            f"{alpha_path}: vectors of {alpha.n_states} values, the model has "
            f"{model.n_states} states"
        )
    policy = AlphaVectorPolicy.from_alpha(alpha, model.actions)
    pg_path = Path(f"{prefix}.pg")
    if not pg_path.is_file():
        return policy, None, f"{pg_path} does not exist"
    rows = read_pg(pg_path)
    if rows.successors.shape[1] != model.n_observations:
        raise AtepomdpError(
            f"{pg_path}: {rows.successors.shape[1]} observations per node, the model has "
            f"{model.n_observations}"
        )
    nodes = {int(n) for n in rows.nodes}
    outside = [int(s) for s in rows.successors.flat if s != IMPOSSIBLE and int(s) not in nodes]
    if outside:
        return (
            policy,
            None,
            (
                f"{pg_path} is not a closed graph (it names node {outside[0]}, which it does not "
                "hold: a run stopped at its horizon)"
            ),
        )
    graph = PolicyGraph(rows, alpha, model.actions, model.observations)
    residual = bellman_residual(model, graph, alpha.vectors)
    if residual > GRAPH_TOLERANCE * max(1.0, float(np.abs(alpha.vectors).max())):
        return (
            policy,
            None,
            (
                f"{pg_path} does not fit {alpha_path} as a closed graph (one step of it changes "
                f"the vectors by {residual:.3g}): it is the last epoch of a run stopped at its "
                "horizon, whose successors are the previous epoch's vectors"
            ),
        )
    return policy, graph, ""
