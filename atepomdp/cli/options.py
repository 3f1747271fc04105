"""Arguments and options shared by several subcommands, defined once."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import click

from atepomdp.ate.beliefs import BELIEFS
from atepomdp.ate.planning import AUTO_MAX_STATES, STRATEGIES
from atepomdp.layouts.parser import Layout
from atepomdp.simulation.world import ORDERS

if TYPE_CHECKING:
    from atepomdp.pomdp.model import TabularPOMDP
    from atepomdp.pomdp.policy import AlphaVectorPolicy, PolicyGraph
    from atepomdp.simulation.loop import SimulationConfig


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


belief_option = click.option(
    "--belief",
    type=click.Choice(BELIEFS),
    default=None,
    help="ATE teams: initial belief b_partial or b_full (default partial).",
)
"""The ATE robot's initial belief."""

order_option = click.option(
    "--order",
    type=click.Choice(ORDERS),
    default="random",
    show_default=True,
    help="Tasks in any order, or in an arranged order per episode.",
)
"""The episodes' task order."""

seed_option = click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
"""The simulation's seed (episode e's start, order and choices)."""

collision_cost_option = click.option(
    "--collision-cost",
    type=click.IntRange(min=0),
    default=1,
    show_default=True,
    help="Steps the person spends warning after a collision.",
)
"""How many steps a collision costs the person."""

threshold_option = click.option(
    "--threshold",
    type=click.IntRange(min=0),
    default=3,
    show_default=True,
    help="Distance team: how close the person must be to an object.",
)
"""The Distance robot's threshold."""


def simulation_config(
    team: str,
    belief: str | None,
    order: str,
    location_observations: bool = False,
    **fields: object,
) -> SimulationConfig:
    """The configuration the options give; a usage error for an option the team does not
    take (--belief or --location-observations without a model, S in arranged order)."""
    from atepomdp.errors import SimulationError
    from atepomdp.simulation import SimulationConfig, teams

    chosen = teams.get(team)
    if belief is not None and not chosen.ate:
        raise click.UsageError(f"--belief applies to the ATE teams only, not to {team!r}")
    if location_observations and not chosen.ate:
        raise click.UsageError(
            f"--location-observations applies to the ATE teams only, not to {team!r}"
        )
    if order not in chosen.orders:
        raise click.UsageError(
            f"--team {team} runs with --order random only: {chosen.label} selects tasks by "
            "its own preference and cannot uphold an arranged order (dissertation §4.1.2)"
        )
    config = SimulationConfig(
        team=team,
        belief=belief,
        order=order,
        location_observations=location_observations,
        **fields,  # type: ignore[arg-type]
    )
    try:
        config.check()
    except SimulationError as exc:
        raise click.UsageError(str(exc)) from None
    return config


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
