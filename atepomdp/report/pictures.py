"""Layout pictures for the report, drawn by `atepomdp.render`.

A thin adapter: the gridworld itself (figures 4.3, 4.5, 4.9) and the person's learned
trajectories from each perspective, both written atomically by `render.save_png`, and
drawn again only when the layout file is newer than the pictures.
"""

from __future__ import annotations

from pathlib import Path

from atepomdp import layouts, render
from atepomdp.behaviours import learn_behaviours


def layout_pictures(layout_name: str, folder: Path) -> list[Path]:
    """Write `<layout>.png` and `<layout>-trajectories.png` into `folder`; their paths."""
    layout = layouts.load(layout_name)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    wanted = [folder / f"{layout_name}.png", folder / f"{layout_name}-trajectories.png"]
    source = Path(str(layout.source))
    if source.is_file() and all(
        p.is_file() and p.stat().st_mtime >= source.stat().st_mtime for p in wanted
    ):
        return wanted  # drawn by an earlier run from the same layout file
    plain = render.save_png(render.figure([layout]), folder / f"{layout_name}.png")
    paths = render.save_png(
        render.behaviour_figure(learn_behaviours(layout)),
        folder / f"{layout_name}-trajectories.png",
    )
    return [plain, paths]
