"""`atepomdp evaluate MODEL PREFIX --episodes N`: the mean discounted return of a solution.

Runs N seeded episodes of the policy in PREFIX.alpha (tracking the belief) or, with
``--follow graph``, of the controller in PREFIX.pg, and prints the mean discounted return
with its 95% interval beside the solver's value at the start belief (and a closed graph's
exact value). ``--csv`` writes the per-episode returns. A progress bar shows on a terminal.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from atepomdp.cli.options import MAX_EPISODES, jobs_option, read_solution


@click.command("evaluate")
@click.argument("model_file", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.argument("prefix", type=click.Path(path_type=Path), metavar="SOLUTION_PREFIX")
@click.option(
    "--episodes",
    type=click.IntRange(min=1, max=MAX_EPISODES),
    default=1000,
    show_default=True,
    help="Episodes to simulate.",
)
@click.option(
    "--horizon",
    type=click.IntRange(min=1),
    default=None,
    help="Steps per episode (default: until the rest is worth less than 1e-6, or a "
    "terminal state).",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@jobs_option
@click.option(
    "--follow",
    type=click.Choice(["belief", "graph"]),
    default="belief",
    show_default=True,
    help="Act on the tracked belief with PREFIX.alpha, or follow PREFIX.pg's nodes.",
)
@click.option(
    "--csv",
    "csv_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write one row per episode (return, total reward, steps, terminated).",
)
@click.pass_context
def command(
    ctx: click.Context,
    model_file: Path,
    prefix: Path,
    episodes: int,
    horizon: int | None,
    seed: int,
    jobs: int,
    follow: str,
    csv_path: Path | None,
) -> None:
    """Simulate the solution at SOLUTION_PREFIX on MODEL (.POMDP or .pomdpx)."""
    from atepomdp._io import write_csv
    from atepomdp.formats import read_model
    from atepomdp.pomdp.evaluation import evaluate, evaluate_exact

    verbosity = (ctx.obj or {}).get("verbosity", 0)
    model = read_model(model_file)
    policy, graph, why_not = read_solution(prefix, model)
    if follow == "graph" and graph is None:
        raise click.UsageError(f"--follow graph: {why_not}")
    chosen = graph if follow == "graph" else policy
    if verbosity >= 0 and sys.stderr.isatty():
        with click.progressbar(length=episodes, label="episodes", file=sys.stderr) as bar:
            result = evaluate(model, chosen, episodes, horizon, seed, jobs, progress=bar.update)
    else:
        result = evaluate(model, chosen, episodes, horizon, seed, jobs)
    how = (
        f"the policy graph ({len(graph)} nodes)"
        if follow == "graph" and graph is not None
        else f"the belief ({len(policy)} vectors)"
    )
    click.echo(f"followed: {how}")
    click.echo(f"episodes: {result.episodes}, horizon {result.horizon}, seed {seed}")
    click.echo(
        f"mean discounted return: {result.mean:.6g} (standard error {result.stderr:.3g}; "
        f"95% interval [{result.low:.6g}, {result.high:.6g}])"
    )
    click.echo(f"solver's value at the start belief: {policy.value(model.start):.10g}")
    if graph is not None:
        exact = evaluate_exact(model, graph, horizon=horizon)
        click.echo(f"exact value of the policy graph: {exact:.10g}")
    ended = int(result.returns["terminated"].sum())
    click.echo(f"episodes that reached a terminal state: {ended}")
    if csv_path is not None:
        write_csv(csv_path, result.returns)
        if verbosity >= 0:
            click.echo(f"wrote {csv_path}")
