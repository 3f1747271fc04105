"""`atepomdp simulate LAYOUT --team T`: run the HRC simulation and print the summary table.

The table has the metrics of tables 4.1–4.12 (mean and σ over the episodes) per teammate;
``--csv`` writes one row per episode and teammate; ``--trace`` prints the first episode
step by step (who thinks, who acts where, the robot's belief, each collision). The ATE
teams solve their models with pomdp-solve once and reuse them from the on-disk cache;
``ate-d-full`` / ``ate-s-full`` think with the full ATE-POMDP of every perspective
(no perspective oracle). ``--location-observations`` (ATE teams) builds the robot's
models with (move, cell) observations: it sees the person's move and the cell the person
then stands in. ``--people N`` runs a team with N people (the CSV has a row per person);
``--person MODEL`` says how they walk (`atepomdp.simulation.people.PersonModel`), and
``--robust`` gives an ATE robot the robust models of that walk.
"""

from __future__ import annotations

from pathlib import Path

import click

from atepomdp import _io
from atepomdp.cli.options import (
    MAX_EPISODES,
    ate_method_option,
    belief_option,
    collision_cost_option,
    layout_argument,
    order_option,
    pomdp_solve_option,
    seed_option,
    simulation_config,
    threshold_option,
)
from atepomdp.layouts import Layout
from atepomdp.simulation import format_summary, simulate, summary, teams
from atepomdp.simulation.people import PERSON_MODELS
from atepomdp.simulation.robots.ate import DEFAULT_TIMING, TIMINGS


@click.command("simulate")
@layout_argument
@click.option(
    "--team",
    type=click.Choice(teams.names()),
    default="none",
    show_default=True,
    help="Who works with the person.",
)
@belief_option
@order_option
@click.option(
    "--episodes", type=click.IntRange(min=1, max=MAX_EPISODES), default=20, show_default=True
)
@seed_option
@collision_cost_option
@threshold_option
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
@click.option(
    "--people",
    type=click.IntRange(min=1, max=9),
    default=1,
    show_default=True,
    help="People the robot works with (several: random order; teams "
    + ", ".join(t.name for t in teams.teams(lambda t: t.crowd))
    + ").",
)
@click.option(
    "--person",
    "person",
    default="learned",
    show_default=True,
    metavar="MODEL",
    help="How the people walk: " + ", ".join(PERSON_MODELS) + " (joined with +).",
)
@click.option(
    "--robust",
    is_flag=True,
    help="ATE teams: models of the person model's paths, pauses and noisy sensor.",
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
    people: int,
    person: str,
    robust: bool,
) -> None:
    """Simulate a team on LAYOUT (a shipped name or a layout file) and summarise it."""
    chosen = teams.get(team)
    config = simulation_config(
        team,
        belief,
        order,
        location_observations,
        episodes=episodes,
        seed=seed,
        collision_cost=collision_cost,
        threshold=threshold,
        method=method,
        binary=binary,
        timing=timing,
        people=people,
        person=person,
        robust=robust,
    )
    from atepomdp.behaviours import learn_behaviours

    lines: list[str] | None = [] if trace else None
    frame = simulate(layout, config, behaviours=learn_behaviours(layout), trace=lines)
    if lines:
        click.echo("\n".join(lines))
        click.echo()
    label = chosen.group_label(frame["belief"].iloc[0] if chosen.ate else "")
    if location_observations:
        label += ", location observations"
    if people > 1:
        label += f", {people} people"
    if person != "learned" or robust:
        label += f", person {config.person_model.name}" + (" (robust models)" if robust else "")
    title = (
        f"{layout.name}, {order} order, {label}: {episodes} episodes, seed {seed}, "
        f"collision cost {collision_cost}"
    )
    click.echo(format_summary(summary(frame), title))
    if csv_path is not None:
        _io.write_csv(csv_path, frame)
        click.echo(f"wrote {csv_path} ({len(frame)} rows)")
