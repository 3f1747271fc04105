"""`atepomdp replay FILE`: run a play recording's episodes again through the simulation.

Each episode is printed step by step as the simulation runs it again with the person's
recorded actions, with its result rows; the command fails (exit 1) when a step or a
result differs from the recording.
"""

from __future__ import annotations

from pathlib import Path

import click

from atepomdp.errors import AtepomdpError

#: the result columns printed per teammate
COLUMNS = ("tasks", "thinking", "acting", "warning", "idle", "total_time", "collisions", "resets")


@click.command("replay")
@click.argument("path", type=click.Path(dir_okay=False, path_type=Path), metavar="FILE")
@click.option(
    "--episode",
    "only",
    type=click.IntRange(min=0),
    default=None,
    help="Replay only the record of this episode number (default: every record).",
)
@click.option("--steps/--no-steps", default=True, help="Print every step (default) or not.")
def command(path: Path, only: int | None, steps: bool) -> None:
    """Replay every episode recorded in FILE and check it gives the same results."""
    from atepomdp.play.record import describe_record, read_records, replay

    records = read_records(path)
    if only is not None:
        records = [r for r in records if r["episode"] == only]
    if not records:
        which = "no episode" if only is None else f"no episode {only}"
        raise AtepomdpError(f"{path}: {which} recorded")
    failed = []
    for record in records:
        result = replay(record)
        click.echo(f"== {result.where}: {describe_record(record)}")
        if steps:
            for step in result.steps:
                click.echo(step.line)
        header = "".join(f"{c:>12}" for c in COLUMNS)
        click.echo(f"{'':10}{header}")
        for row in result.rows:
            click.echo(f"{row['teammate']:10}" + "".join(f"{row[c]:>12}" for c in COLUMNS))
        if result.same:
            click.echo("replayed: the same steps and results as recorded")
        else:
            failed.append(result.where)
            for difference in result.differences:
                click.echo(f"DIFFERS: {difference}")
    if failed:
        raise AtepomdpError(f"{len(failed)} episode(s) replay differently: {', '.join(failed)}")
    click.echo(f"{len(records)} episode(s) replayed, every one as recorded")
