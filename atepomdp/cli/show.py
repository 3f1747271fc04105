"""`atepomdp show LAYOUT`: the grid and the person's trajectories from each perspective.

Prints the grid with row and column numbers, then per perspective its trajectories as
move lists and as small grids with arrows; `--png FILE` also draws them as a picture.
"""

from __future__ import annotations

from pathlib import Path

import click

from atepomdp.cli.options import layout_argument
from atepomdp.layouts import Layout


@click.command("show")
@layout_argument
@click.option(
    "--perspective",
    "-p",
    "perspectives",
    multiple=True,
    metavar="P",
    help="Show only this perspective (H, H1, or an object's name); repeatable.",
)
@click.option(
    "--png",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also draw the grid and the trajectories into this PNG file.",
)
@click.option(
    "--grid-only",
    is_flag=True,
    help="Only the grid: no trajectories (in the printout and the picture).",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Seed of the Q-learning that learns the person's trajectories.",
)
@click.pass_context
def command(
    ctx: click.Context,
    layout: Layout,
    perspectives: tuple[str, ...],
    png: Path | None,
    grid_only: bool,
    seed: int,
) -> None:
    """Print LAYOUT (a shipped name or a file) and the person's trajectories in it."""
    from atepomdp import render
    from atepomdp.behaviours import QLearningConfig, learn_behaviours

    known = layout.perspectives()
    for p in perspectives:
        if p not in known:
            raise click.BadParameter(
                f"{p!r} is not a perspective of {layout.name} ({', '.join(known)})",
                ctx=ctx,
                param_hint="'--perspective'",
            )
    chosen = list(dict.fromkeys(perspectives)) or known
    if png is not None and (png.is_dir() or not png.parent.is_dir()):
        raise click.BadParameter(
            f"{png}: expected a file name in an existing folder", ctx=ctx, param_hint="'--png'"
        )
    starts = ", ".join(
        f"{name} at row {r} col {c}"
        for name, (r, c) in zip(layout.start_names, layout.starts, strict=True)
    )
    click.echo(f"{layout.name}: {layout.n_rows}x{layout.n_cols} grid from {layout.source}")
    if layout.description:
        click.echo(layout.description)
    click.echo(f"start: {starts}; objects: {' '.join(layout.tasks)}")
    click.echo("")
    click.echo(render.ascii_layout(layout))
    behaviours = None
    if not grid_only:
        behaviours = learn_behaviours(layout, QLearningConfig(seed=seed))
        for p in chosen:
            r, c = layout.cell_of(p)
            kind = "start" if layout.is_start(p) else f"after collecting {p}"
            trajectories = behaviours.from_perspective(p)
            click.echo("")
            click.echo(f"perspective {p} ({kind}, row {r} col {c}):")
            if not trajectories:  # the only object: nothing is left to collect from here
                click.echo("  no other object to collect")
                continue
            width = max(len(t.task) for t in trajectories)
            for t in trajectories:
                note = "  [stated in the layout]" if t.explicit else ""
                click.echo(
                    f"  -> {t.task:<{width}} {len(t):>2} actions: {' '.join(t.labels)}{note}"
                )
            click.echo("")
            for line in render.ascii_trajectories(trajectories, layout).splitlines():
                click.echo(f"  {line}")
    if png is not None:
        if behaviours is None:
            fig = render.figure([layout], title=None)
        else:
            fig = render.behaviour_figure(behaviours, chosen)
        render.save_png(fig, png)
        click.echo("")
        click.echo(f"wrote {png}")
