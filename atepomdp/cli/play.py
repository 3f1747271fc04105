"""`atepomdp play LAYOUT --team T`: a page on loopback where a real person works beside the
robot, one step of the simulation per step of the person, each episode recorded.

The command prints the page's address and serves it until Ctrl-C. The robot acts under
the team's rules exactly as in `simulate` (the same seed gives the same starts and
orders, and the robot answers the person's steps as it answers the simulated person's);
``--record FILE`` adds each finished episode to a JSON Lines file, whole or not at all
(`atepomdp replay FILE` runs it again).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from atepomdp.cli.options import (
    MAX_EPISODES,
    ate_method_option,
    belief_option,
    collision_cost_option,
    layout_argument,
    order_option,
    seed_option,
    simulation_config,
    threshold_option,
)
from atepomdp.layouts import Layout
from atepomdp.play.session import playable_teams


@click.command("play")
@layout_argument
@click.option(
    "--team",
    type=click.Choice(playable_teams()),
    default="ate-d",
    show_default=True,
    help="The robot beside the person.",
)
@belief_option
@order_option
@click.option(
    "--episodes", type=click.IntRange(min=1, max=MAX_EPISODES), default=5, show_default=True
)
@seed_option
@collision_cost_option
@threshold_option
@ate_method_option
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="The address to listen on (loopback: only this machine reaches the page).",
)
@click.option(
    "--port",
    type=click.IntRange(min=0, max=65535),
    default=8765,
    show_default=True,
    help="The port to listen on (0 picks a free one).",
)
@click.option(
    "--record",
    "record_path",
    type=click.Path(path_type=Path),
    default=None,
    help="Add each finished episode to this JSON Lines file (made if missing).",
)
@click.pass_context
def command(
    ctx: click.Context,
    layout: Layout,
    team: str,
    belief: str | None,
    order: str,
    episodes: int,
    seed: int,
    collision_cost: int,
    threshold: int,
    method: str,
    host: str,
    port: int,
    record_path: Path | None,
) -> None:
    """Serve a page where a person plays LAYOUT (a shipped name or a file) beside a robot."""
    from atepomdp.behaviours import learn_behaviours
    from atepomdp.play.record import append_record, check_record_file
    from atepomdp.play.server import PlayServer
    from atepomdp.play.session import PlaySession
    from atepomdp.simulation import teams

    quiet = (ctx.obj or {}).get("verbosity", 0) < 0
    config = simulation_config(
        team,
        belief,
        order,
        episodes=episodes,
        seed=seed,
        collision_cost=collision_cost,
        threshold=threshold,
        method=method,
    )
    if record_path is not None:
        check_record_file(record_path)

    def on_record(record: dict[str, Any]) -> None:
        """Add the episode to the recording, and say so on the terminal."""
        rows = record["metrics"]
        where = ""
        if record_path is not None:
            try:
                append_record(record_path, record)
            except Exception as exc:
                click.echo(f"Error: episode {record['episode'] + 1} not recorded: {exc}", err=True)
                raise
            where = f", recorded in {record_path}"
        if not quiet:
            click.echo(
                f"episode {record['episode'] + 1} of {episodes}: total time "
                f"{rows[0]['total_time']}, collisions {rows[0]['collisions']}{where}"
            )

    session = PlaySession(layout, config, learn_behaviours(layout), on_record=on_record)
    if not quiet and teams.get(team).ate:
        click.echo("solving the robot's models (once: they are cached) ...")
    ready = session.prepare()
    if not quiet and ready:
        click.echo(f"{ready} model(s) ready")
    server = PlayServer(session, host, port)
    click.echo(f"Open {server.url} in a browser (Ctrl-C stops the server).")
    try:
        server.serve_forever()
    finally:
        server.server_close()
