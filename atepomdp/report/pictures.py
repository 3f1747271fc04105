"""Layout pictures for the report, drawn by `atepomdp.render` (owned by the render module).

A thin adapter: if the render module is not installed the report goes without
pictures and says so, rather than drawing layouts a second way here.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path


def render_available() -> bool:
    """Whether `atepomdp.render` exists in this installation."""
    return importlib.util.find_spec("atepomdp.render") is not None


def layout_picture(layout: str, path: Path) -> Path | None:
    """Draw one layout as PNG at `path` through `atepomdp.render`; None if unavailable."""
    if not render_available():
        return None
    from atepomdp import layouts, render

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.tmp.png")
    render.render_png(layouts.load(layout), temporary)
    temporary.replace(path)
    return path
