"""`atepomdp layouts`: the shipped layouts with their size, start cells and objects."""

from __future__ import annotations

import click


@click.command("layouts")
@click.option("--paths", is_flag=True, help="Also print each layout's file (to copy and edit).")
def command(paths: bool) -> None:
    """List the shipped gridworld layouts (give a name to `atepomdp show` or `build`)."""
    from atepomdp import layouts

    rows = [("name", "size", "starts", "objects", "description")]
    files = [""]
    for name in layouts.names():
        layout = layouts.load(name)
        rows.append(
            (
                layout.name,
                f"{layout.n_rows}x{layout.n_cols}",
                " ".join(layout.start_names),
                " ".join(layout.tasks),
                layout.description,
            )
        )
        files.append(str(layouts.file_of(name)))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]) - 1)]
    for row, path in zip(rows, files, strict=True):
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=False)]
        click.echo("  ".join([*cells, row[-1]]).rstrip())
        if paths and path:
            click.echo(f"    {path}")
