"""Arguments and options shared by several subcommands, defined once."""

from __future__ import annotations

from pathlib import Path

import click


def _load_layout(ctx: click.Context, param: click.Parameter, value: str):
    """A shipped layout's name or a layout file; an unknown name is a usage error."""
    from atepomdp import layouts

    if not Path(value).exists() and value not in layouts.names():
        raise click.BadParameter(
            f"{value!r} is neither a layout file nor a shipped layout "
            f"({', '.join(layouts.names())})"
        )
    return layouts.load(value)


layout_argument = click.argument("layout", callback=_load_layout, metavar="LAYOUT")
"""The LAYOUT argument: the command receives the loaded `Layout`."""
