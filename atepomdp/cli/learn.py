"""`atepomdp learn --from FILE... --out behaviours.json`: the paths people took in play
recordings, per (perspective, task), with their counts and frequencies.

The file's format is `atepomdp.play.observed`'s; `atepomdp build LAYOUT --behaviours
behaviours.json` builds the ATE models of the most frequent path per pair.
"""

from __future__ import annotations

from pathlib import Path

import click


@click.command("learn")
@click.option(
    "--from",
    "sources",
    type=click.Path(dir_okay=False, path_type=Path),
    multiple=True,
    required=True,
    help="A play recording (JSON Lines); give several with --from each.",
)
@click.option(
    "--out",
    "out_path",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="The behaviours file to write (JSON).",
)
@click.pass_context
def command(ctx: click.Context, sources: tuple[Path, ...], out_path: Path) -> None:
    """Count the paths participants took per (perspective, task) in the recordings."""
    from atepomdp.play.observed import learn_paths, write_observed
    from atepomdp.play.record import read_records

    quiet = (ctx.obj or {}).get("verbosity", 0) < 0
    records = [record for source in sources for record in read_records(source)]
    observed = learn_paths(records, [str(s) for s in sources])
    write_observed(out_path, observed)
    if quiet:
        return
    for perspective, task in observed.pairs():
        paths = observed.paths(perspective, task)
        total = sum(count for _, count in paths)
        best, count = paths[0]
        click.echo(
            f"{perspective} -> {task}: {len(paths)} path(s) in {total} walk(s); most frequent "
            f"({count}/{total}): {' '.join(best)}"
        )
    click.echo(
        f"{out_path}: {len(observed.pairs())} (perspective, task) pairs from "
        f"{observed.episodes} episode(s) on {observed.layout.name}"
    )
