"""`atepomdp plot ...`: pictures of a model's solution, written as PNG, SVG or PDF.

``plot policy-graph MODEL --solution PREFIX --out FILE`` draws PREFIX.pg with a belief
pie per node (``--out FILE.dot`` writes the Graphviz source instead); ``plot
value-function`` draws PREFIX.alpha; ``plot belief-space`` draws sampled beliefs (and
belief trajectories), coloured by the solution's best action when one is given.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import click

from atepomdp.cli.options import read_solution

if TYPE_CHECKING:
    from click.decorators import FC

model_argument = click.argument(
    "model_file", type=click.Path(exists=True, dir_okay=False, path_type=Path), metavar="MODEL"
)
out_option = click.option(
    "--out",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="The picture to write (.png, .svg or .pdf).",
)
states_option = click.option(
    "--states",
    default=None,
    help="States to project onto, comma-separated (default: those of the start belief).",
)


def solution_option(required: bool, help: str) -> Callable[[FC], FC]:
    """The --solution PREFIX option (the command receives it as ``prefix``)."""
    return click.option(
        "--solution",
        "prefix",
        type=click.Path(path_type=Path),
        required=required,
        default=None,
        help=help,
    )


def _states(value: str | None) -> list[str] | None:
    """The --states list."""
    return [s.strip() for s in value.split(",") if s.strip()] if value else None


def _written(ctx: click.Context, path: Path) -> None:
    """Say what was written (unless quiet)."""
    if (ctx.obj or {}).get("verbosity", 0) >= 0:
        click.echo(f"wrote {path}")


@click.group("plot")
def command() -> None:
    """Draw a policy graph, a value function or a belief space."""


@command.command("policy-graph")
@model_argument
@solution_option(True, "The solution prefix (PREFIX.alpha and PREFIX.pg).")
@click.option(
    "--out",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="The picture to write (.png, .svg, .pdf), or .dot for the Graphviz source.",
)
@click.option(
    "--layout",
    type=click.Choice(["auto", "dot", "matplotlib"]),
    default="auto",
    show_default=True,
    help="Graphviz's layered layout, our own, or dot when installed.",
)
@click.option("--all-nodes", is_flag=True, help="Draw nodes the start belief never reaches too.")
@click.option(
    "--beliefs",
    type=click.Choice(["simulate", "sample"]),
    default="simulate",
    show_default=True,
    help="Node beliefs: the mean belief while the node acts, or where its vector is best.",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.pass_context
def policy_graph(
    ctx: click.Context,
    model_file: Path,
    prefix: Path,
    out: Path,
    layout: str,
    all_nodes: bool,
    beliefs: str,
    seed: int,
) -> None:
    """Draw the policy graph of the solution at PREFIX for MODEL."""
    from atepomdp._io import write_text
    from atepomdp.formats import read_model
    from atepomdp.pomdp.belief_space import estimate_belief_for_nodes
    from atepomdp.pomdp.pictures import plot_policy_graph, policy_graph_dot, save_figure

    model = read_model(model_file)
    _, graph, why_not = read_solution(prefix, model)
    if graph is None:
        raise click.UsageError(f"no policy graph to draw: {why_not}")
    if out.suffix.lower() == ".dot":
        write_text(out, policy_graph_dot(model, graph, reachable_only=not all_nodes))
    else:
        node_beliefs = estimate_belief_for_nodes(model, graph, beliefs, seed=seed)
        fig = plot_policy_graph(
            model, graph, beliefs=node_beliefs, layout=layout, reachable_only=not all_nodes
        )
        save_figure(fig, out)
    _written(ctx, out)


@command.command("value-function")
@model_argument
@solution_option(True, "The solution prefix (PREFIX.alpha).")
@out_option
@states_option
@click.pass_context
def value_function(
    ctx: click.Context, model_file: Path, prefix: Path, out: Path, states: str | None
) -> None:
    """Draw the value function of the solution at PREFIX for MODEL."""
    from atepomdp.formats import read_model
    from atepomdp.pomdp.pictures import plot_value_function, save_figure

    model = read_model(model_file)
    policy, _, _ = read_solution(prefix, model)
    save_figure(plot_value_function(model, policy, states=_states(states)), out)
    _written(ctx, out)


@command.command("belief-space")
@model_argument
@out_option
@solution_option(False, "Colour the beliefs by this solution's best action (PREFIX.alpha).")
@click.option(
    "-n",
    "--n",
    "count",
    type=click.IntRange(min=1),
    default=500,
    show_default=True,
    help="How many beliefs to sample.",
)
@click.option(
    "--method",
    type=click.Choice(["random", "regular", "trajectories"]),
    default="random",
    show_default=True,
)
@click.option(
    "--trajectories",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Belief trajectories to draw (following the solution, else random actions).",
)
@click.option(
    "--horizon",
    type=click.IntRange(min=1),
    default=20,
    show_default=True,
    help="Steps of each trajectory.",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@states_option
@click.pass_context
def belief_space(
    ctx: click.Context,
    model_file: Path,
    out: Path,
    prefix: Path | None,
    count: int,
    method: str,
    trajectories: int,
    horizon: int,
    seed: int,
    states: str | None,
) -> None:
    """Draw sampled beliefs of MODEL (and belief trajectories)."""
    from atepomdp.formats import read_model
    from atepomdp.pomdp.belief_space import belief_trajectories, sample_belief_space
    from atepomdp.pomdp.pictures import plot_belief_space, save_figure

    model = read_model(model_file)
    policy = read_solution(prefix, model)[0] if prefix is not None else None
    beliefs = sample_belief_space(model, count, method, seed, horizon=horizon, policy=policy)
    paths = belief_trajectories(model, trajectories, seed, horizon=horizon, policy=policy)
    fig = plot_belief_space(
        model, beliefs, policy=policy, trajectories=paths, states=_states(states)
    )
    save_figure(fig, out)
    _written(ctx, out)
