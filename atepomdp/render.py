"""Pictures of layouts and behaviours: an ASCII grid for terminals, PNGs for people.

The PNGs stand in for the dissertation's lost figures: the gridworlds (3.1, 4.3, 4.5,
4.9) and the person's trajectories from each perspective (3.2, 3.7). Cells are light
squares, the person's start cells blue, the objects red (the dissertation's colours);
each trajectory is a chain of arrows in its own colour, ending in a cross where the
object is collected, and offset a little from the others so shared stretches stay
visible.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from atepomdp import _io
from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import RenderError
from atepomdp.gridworld import Move
from atepomdp.layouts import EMPTY, Layout

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

ASCII_ARROWS = {Move.UP: "^", Move.DOWN: "v", Move.LEFT: "<", Move.RIGHT: ">"}

START_COLOUR = "#3b6fb6"
OBJECT_COLOUR = "#c8403a"
CELL_COLOUR = "#f4f1ea"
LINE_COLOUR = "#b9b3a6"
# trajectory colours: distinct from the start blue and object red, readable on cream
TRAJECTORY_COLOURS = ("#2a9d5c", "#e08a1e", "#7b4fa8", "#1f9bb0", "#a0522d", "#c2378a")


def ascii_grid(layout: Layout, trajectory: Trajectory | None = None) -> list[str]:
    """The grid as text rows, cells two characters apart; a trajectory's moves as arrows.

    Letters stay visible: a move made from an object's or a start's cell is not drawn.
    """
    rows = [[layout.char_at((r, c)) for c in range(layout.n_cols)] for r in range(layout.n_rows)]
    if trajectory is not None:
        for cell, move in zip(trajectory.cells, trajectory.moves, strict=True):
            if move in ASCII_ARROWS and rows[cell[0]][cell[1]] == EMPTY:
                rows[cell[0]][cell[1]] = ASCII_ARROWS[move]
    return [" ".join(row) for row in rows]


def ascii_layout(layout: Layout) -> str:
    """The grid with row and column numbers, for `atepomdp show`."""
    width = len(str(layout.n_rows - 1))
    head = " " * (width + 2) + " ".join(str(c % 10) for c in range(layout.n_cols))
    body = [f"{r:>{width}}  {line}" for r, line in enumerate(ascii_grid(layout))]
    return "\n".join([head, *body])


def ascii_trajectories(trajectories: Sequence[Trajectory], layout: Layout) -> str:
    """Small grids side by side, one per trajectory, each titled `-> TASK (length)`."""
    if not trajectories:
        return ""
    width = 2 * layout.n_cols - 1
    gap = "   "
    titles = [f"-> {t.task} ({len(t)})".ljust(width) for t in trajectories]
    grids = [ascii_grid(layout, t) for t in trajectories]
    lines = [gap.join(titles).rstrip()]
    for r in range(layout.n_rows):
        lines.append(gap.join(g[r].ljust(width) for g in grids).rstrip())
    return "\n".join(lines)


def _trajectory_colour(index: int) -> str:
    """The colour of the `index`-th trajectory of a panel."""
    return TRAJECTORY_COLOURS[index % len(TRAJECTORY_COLOURS)]


def draw_layout(
    ax: Axes,
    layout: Layout,
    trajectories: Sequence[Trajectory] = (),
    title: str | None = None,
    legend: bool = True,
) -> None:
    """Draw a layout (and trajectories over it) on a matplotlib Axes.

    The view is fixed to the grid first, so patches are added as plain artists: the
    data limits `add_patch` would update from every arrow's path are never read."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

    ax.set_xlim(-0.5, layout.n_cols - 0.5)
    ax.set_ylim(layout.n_rows - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.add_artist(
        Rectangle(
            (-0.5, -0.5),
            layout.n_cols,
            layout.n_rows,
            facecolor=CELL_COLOUR,
            edgecolor=LINE_COLOUR,
            linewidth=1.0,
            zorder=0,
        )
    )
    columns = [c - 0.5 for c in range(1, layout.n_cols)]
    rows = [r - 0.5 for r in range(1, layout.n_rows)]
    ax.vlines(columns, -0.5, layout.n_rows - 0.5, colors=LINE_COLOUR, linewidth=1.0, zorder=0.5)
    ax.hlines(rows, -0.5, layout.n_cols - 0.5, colors=LINE_COLOUR, linewidth=1.0, zorder=0.5)
    marked = [(name, cell, OBJECT_COLOUR) for name, cell in layout.objects.items()]
    marked += [
        (name, cell, START_COLOUR)
        for name, cell in zip(layout.start_names, layout.starts, strict=True)
    ]
    for name, (r, c), colour in marked:
        ax.add_artist(
            FancyBboxPatch(
                (c - 0.36, r - 0.36),
                0.72,
                0.72,
                boxstyle="round,pad=0,rounding_size=0.12",
                facecolor=colour,
                edgecolor="none",
                alpha=0.92,
                zorder=1,
            )
        )
        ax.text(
            c,
            r,
            name if len(name) == 1 else f"{name[0]}$_{{{name[1:]}}}$",
            ha="center",
            va="center",
            color="white",
            fontsize=15 if len(name) == 1 else 14,
            fontweight="bold",
            zorder=2,
        )
    n = len(trajectories)
    labelled = set(layout.objects.values()) | set(layout.starts)
    handles = []
    for i, t in enumerate(trajectories):
        colour = _trajectory_colour(i)
        shift = (i - (n - 1) / 2) * min(0.1, 0.4 / max(n, 1))
        for cell, move, nxt in zip(t.cells, t.moves, [*t.cells[1:], t.end], strict=True):
            if move is Move.COLLECT or nxt == cell:
                continue
            # shorten each arrow so it starts and ends clear of letters and neighbours
            trim_a = 0.38 if cell in labelled else 0.1
            trim_b = 0.38 if nxt in labelled else 0.1
            dy, dx = nxt[0] - cell[0], nxt[1] - cell[1]
            start = (cell[1] + shift + dx * trim_a, cell[0] + shift + dy * trim_a)
            end = (nxt[1] + shift - dx * trim_b, nxt[0] + shift - dy * trim_b)
            ax.add_artist(
                FancyArrowPatch(
                    start,
                    end,
                    arrowstyle="-|>,head_length=5,head_width=3",
                    mutation_scale=1.5,
                    shrinkA=0,
                    shrinkB=0,
                    color=colour,
                    linewidth=2.4,
                    capstyle="round",
                    zorder=3,
                )
            )
        # `collect`: a cross in the trajectory's colour on the object's top-right corner
        r, c = t.end
        ax.plot(
            c + 0.34,
            r - 0.34,
            marker="o",
            markersize=13,
            markerfacecolor="white",
            markeredgecolor=colour,
            markeredgewidth=1.8,
            zorder=4,
        )
        ax.plot(
            c + 0.34,
            r - 0.34,
            marker="x",
            markersize=6.5,
            markeredgewidth=2.2,
            color=colour,
            zorder=5,
        )
        label = f"{t.task}: {len(t)} actions" + (" (stated)" if t.explicit else "")
        handles.append(Line2D([], [], color=colour, linewidth=2.4, label=label))
    if title:
        ax.set_title(title, fontsize=13, pad=8)
    if legend and handles:
        ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.02),
            ncol=_legend_columns(layout, len(handles)),
            frameon=False,
            fontsize=9,
            handlelength=1.6,
            columnspacing=1.2,
        )


def _legend_columns(layout: Layout, entries: int) -> int:
    """Legend columns under a panel: as many as fit its width, rows evened out."""
    fit = max(1, min(3, layout.n_cols // 2))
    rows = -(-entries // fit)
    return max(1, -(-entries // rows))


def _panel_grid(count: int) -> tuple[int, int]:
    """Rows and columns of subplots for `count` panels (at most three a row)."""
    cols = min(3, count)
    return (count + cols - 1) // cols, cols


def figure(
    layouts: Sequence[Layout],
    panels: Sequence[tuple[Layout, Sequence[Trajectory], str]] | None = None,
    title: str | None = None,
) -> Figure:
    """A matplotlib Figure: the given layouts plain, or the given (layout, trajectories,
    title) panels; one panel per subplot, at most three a row."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if panels is None:
        panels = [(layout, (), layout.name) for layout in layouts]
    if not panels:
        raise RenderError("nothing to draw")
    n_rows, n_cols = _panel_grid(len(panels))
    cell = 0.62  # inches per grid cell
    biggest = max(max(p[0].n_rows, p[0].n_cols) for p in panels)
    legend_rows = max(
        (-(-len(p[1]) // _legend_columns(p[0], len(p[1]))) for p in panels if p[1]), default=0
    )
    panel_width = biggest * cell + 0.5
    panel_height = biggest * cell + 0.5 + (0.3 * legend_rows + 0.15 if legend_rows else 0)
    width = n_cols * panel_width
    height = n_rows * panel_height + (0.55 if title else 0)
    fig = Figure(figsize=(max(width, 4.2), height), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)  # draw with Agg, whatever backend pyplot may be using
    axes = fig.subplots(n_rows, n_cols, squeeze=False)
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for ax, (layout, trajectories, panel_title) in zip(axes.flat, panels, strict=False):
        draw_layout(ax, layout, trajectories, title=panel_title)
    if title:
        fig.suptitle(title, fontsize=15, fontweight="bold")
    return fig


def behaviour_figure(behaviours: Behaviours, perspectives: Sequence[str] | None = None) -> Figure:
    """One panel per perspective with its trajectories (figures 3.2 and 3.7)."""
    layout = behaviours.layout
    chosen = list(perspectives) if perspectives else layout.perspectives()
    if len(chosen) == 1:
        p = chosen[0]
        panel = (layout, behaviours.from_perspective(p), f"{layout.name}: perspective {p}")
        return figure([layout], [panel])
    panels = [(layout, behaviours.from_perspective(p), f"perspective {p}") for p in chosen]
    return figure([layout], panels, title=f"{layout.name}: the person's trajectories")


def save_png(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write a figure as PNG atomically (`atepomdp._io`); RenderError when it cannot be."""
    target = Path(path)
    if target.is_dir():
        raise RenderError(f"{target}: is a directory, expected a .png file name")
    if not target.parent.is_dir():
        raise RenderError(f"{target}: folder {target.parent} does not exist")
    try:
        return _io.write_png(target, fig, facecolor="white")
    except OSError as exc:
        raise RenderError(f"{target}: cannot write picture: {exc}") from None
