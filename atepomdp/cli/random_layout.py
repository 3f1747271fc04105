"""`atepomdp random-layout --size MxN --objects K [--starts S] --seed N --out FILE`: a
seeded random gridworld written as a layout file (the same seed gives the same bytes)."""

from __future__ import annotations

from pathlib import Path

import click


def _size(ctx: click.Context, param: click.Parameter, value: str) -> tuple[int, int]:
    """ROWSxCOLUMNS as two integers; anything else is a usage error."""
    from atepomdp.errors import LayoutError
    from atepomdp.layouts.generator import parse_size

    try:
        return parse_size(value)
    except LayoutError as exc:
        raise click.BadParameter(exc.message) from None


@click.command("random-layout")
@click.option(
    "--size", required=True, callback=_size, metavar="MxN", help="Rows x columns, e.g. 7x7."
)
@click.option("--objects", type=click.IntRange(min=1), required=True, help="How many objects.")
@click.option(
    "--starts", type=click.IntRange(min=1), default=1, show_default=True, help="Start cells."
)
@click.option("--seed", type=click.IntRange(min=0), required=True, help="The layout's seed.")
@click.option("--name", default=None, help="The layout's name (default: from size, counts, seed).")
@click.option(
    "--out",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="The layout file to write (its folder must exist).",
)
@click.pass_context
def command(
    ctx: click.Context,
    size: tuple[int, int],
    objects: int,
    starts: int,
    seed: int,
    name: str | None,
    out: Path,
) -> None:
    """Write a random layout: objects and start cells on distinct cells of an MxN grid."""
    from atepomdp import _io
    from atepomdp.errors import AtepomdpError
    from atepomdp.layouts.generator import layout_text, random_layout

    layout = random_layout(*size, objects, starts, seed=seed, name=name)
    text = layout_text(layout)
    if not out.parent.is_dir():
        raise AtepomdpError(f"{out}: the folder {out.parent} does not exist")
    _io.write_text(out, text)
    if (ctx.obj or {}).get("verbosity", 0) >= 0:
        click.echo(
            f"wrote {out}: {layout.name}, {layout.n_rows}x{layout.n_cols}, "
            f"{len(layout.objects)} objects, {len(layout.starts)} start cell(s)"
        )
