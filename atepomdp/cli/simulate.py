"""`atepomdp simulate LAYOUT --team T`: run the HRC simulation and print the summary table.

The table has the metrics of tables 4.1–4.12 (mean and σ over the episodes) per teammate;
``--csv`` writes one row per episode and teammate; ``--trace`` prints the first episode
step by step (who thinks, who acts where, the robot's belief, each collision). The ATE
teams solve their models with pomdp-solve once and reuse them from the on-disk cache;
``ate-d-full`` / ``ate-s-full`` think with the full ATE-POMDP of every perspective
(no perspective oracle). ``--location-observations`` (ATE teams) builds the robot's
models with (move, cell) observations: it sees the person's move and the cell the person
then stands in.
"""

from __future__ import annotations

from pathlib import Path

import click

from atepomdp import _io
from atepomdp.ate.beliefs import BELIEFS
from atepomdp.cli.options import (
    MAX_EPISODES,
    ate_method_option,
    layout_argument,
    pomdp_solve_option,
)
from atepomdp.errors import SimulationError
from atepomdp.layouts import Layout
from atepomdp.simulation import SimulationConfig, format_summary, simulate, summary, teams
from atepomdp.simulation.robots.ate import DEFAULT_TIMING, TIMINGS
from atepomdp.simulation.world import ORDERS


@click.command("simulate")
@layout_argument
@click.option(
    "--team",
    type=click.Choice(teams.names()),
    default="none",
    show_default=True,
    help="Who works with the person.",
)
@click.option(
    "--belief",
    type=click.Choice(BELIEFS),
    default=None,
    help="ATE teams: initial belief b_partial or b_full (default partial).",
)
@click.option(
    "--order",
    type=click.Choice(ORDERS),
    default="random",
    show_default=True,
    help="Tasks in any order, or in an arranged order per episode.",
)
@click.option(
    "--episodes", type=click.IntRange(min=1, max=MAX_EPISODES), default=20, show_default=True
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.option(
    "--collision-cost",
    type=click.IntRange(min=0),
    default=1,
    show_default=True,
    help="Steps the person spends warning after a collision.",
)
@click.option(
    "--threshold",
    type=click.IntRange(min=0),
    default=3,
    show_default=True,
    help="Distance team: how close the person must be to an object.",
)
@click.option(
    "--csv",
    "csv_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write one row per episode and teammate to this file.",
)
@click.option("--trace", is_flag=True, help="Print the first episode step by step.")
@ate_method_option
@pomdp_solve_option
@click.option(
    "--location-observations",
    is_flag=True,
    help="ATE teams: observe the person's (move, cell after the move), e.g. left_r2c1.",
)
@click.option(
    "--timing",
    type=click.Choice(TIMINGS),
    default=DEFAULT_TIMING,
    show_default=True,
    help="ATE teams: when the robot acts on a certain belief (the timing study's readings).",
)
def command(
    layout: Layout,
    team: str,
    belief: str | None,
    order: str,
    episodes: int,
    seed: int,
    collision_cost: int,
    threshold: int,
    csv_path: Path | None,
    trace: bool,
    method: str,
    binary: str | None,
    location_observations: bool,
    timing: str,
) -> None:
    """Simulate a team on LAYOUT (a shipped name or a layout file) and summarise it."""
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
        episodes=episodes,
        seed=seed,
        collision_cost=collision_cost,
        threshold=threshold,
        method=method,
        binary=binary,
        location_observations=location_observations,
        timing=timing,
    )
    try:
        config.check()
    except SimulationError as exc:
        raise click.UsageError(str(exc)) from None
    from atepomdp.behaviours import learn_behaviours

    lines: list[str] | None = [] if trace else None
    frame = simulate(layout, config, behaviours=learn_behaviours(layout), trace=lines)
    if lines:
        click.echo("\n".join(lines))
        click.echo()
    label = chosen.group_label(frame["belief"].iloc[0] if chosen.ate else "")
    if location_observations:
        label += ", location observations"
    title = (
        f"{layout.name}, {order} order, {label}: {episodes} episodes, seed {seed}, "
        f"collision cost {collision_cost}"
    )
    click.echo(format_summary(summary(frame), title))
    if csv_path is not None:
        _io.write_csv(csv_path, frame)
        click.echo(f"wrote {csv_path} ({len(frame)} rows)")
