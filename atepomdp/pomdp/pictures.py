"""Pictures of a solution: its policy graph, its value function and its belief space.

``plot_policy_graph(pomdp, controller)`` draws each controller node as a pie of the
belief behind it (`estimate_belief_for_nodes`), outlined in its action's colour and
labelled by the action, with one arrow per successor labelled by its observations. The
layout is Graphviz's layered one (``dot -Tplain``) when ``dot`` is installed, else a
layered layout of its own (depth from the start node); ``policy_graph_dot`` is the dot
source. ``plot_value_function(pomdp, policy)``: one line per vector over b(s) for two
states, a simplex coloured by the best action for three, and for more, slices between
pairs of states (or over three). ``plot_belief_space(pomdp, beliefs)``: the samples (and
belief trajectories) on the same kinds of axes. Figures are drawn with Agg whatever
pyplot's backend; ``save_figure`` writes PNG, SVG or PDF atomically, byte-identical for
the same input.
"""

from __future__ import annotations

import io
import itertools
import math
import os
import shlex
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Patch, Wedge
from matplotlib.path import Path as CurvePath

from atepomdp._io import write_bytes
from atepomdp.errors import RenderError
from atepomdp.pomdp.belief_space import controller_nodes
from atepomdp.pomdp.policy import IMPOSSIBLE, PolicyGraph, PolicyTree, TreeNode

#: What `save_figure` writes, by suffix.
FIGURE_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
LAYOUTS = ("auto", "dot", "matplotlib")

#: States shown by name in pies and legends; the rest are pooled as "other states".
MAX_NAMED_STATES = 10
#: Node box of the layered drawing, in inches: the pie on top, the action below.
NODE_WIDTH, NODE_HEIGHT, PIE_RADIUS = 1.3, 1.35, 0.36
DPI = 110
OTHER_COLOUR = "#bbbbbb"
UNKNOWN_COLOUR = "#eeeeee"


def _palette(name: str, count: int) -> list[Any]:
    """``count`` colours of a matplotlib qualitative map (cycled)."""
    cmap = matplotlib.colormaps[name]
    return [cmap(i % cmap.N) for i in range(count)]


def action_colours(n_actions: int) -> list[Any]:
    """One colour per action (tab10, then tab20 for many)."""
    return _palette("tab10" if n_actions <= 10 else "tab20", n_actions)


def state_colours(count: int) -> list[Any]:
    """Soft colours for the states of belief pies (Set3 without its grey), apart from the
    strong colours of the actions."""
    soft = [c for i, c in enumerate(_palette("Set3", 12)) if i != 8]
    return [soft[i % len(soft)] for i in range(count)]


def _figure(width: float, height: float) -> Figure:
    """A figure drawn by Agg, whatever pyplot's backend is."""
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write a figure as PNG, SVG or PDF (by suffix) so readers see the old file or the
    whole new one; the same figure gives the same bytes."""
    target = Path(path)
    kind = FIGURE_FORMATS.get(target.suffix.lower())
    if kind is None:
        raise RenderError(f"{target}: pictures are {', '.join(FIGURE_FORMATS)} files")
    if target.is_dir():
        raise RenderError(f"{target}: is a folder, expected a file name")
    if not target.parent.is_dir():
        raise RenderError(f"{target}: the folder {target.parent} does not exist")
    buffer = io.BytesIO()
    metadata = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}
    with matplotlib.rc_context({"svg.hashsalt": "atepomdp", "svg.fonttype": "none"}):
        fig.savefig(buffer, format=kind, facecolor="white", metadata=metadata[kind])
    try:
        write_bytes(target, buffer.getvalue())
    except OSError as exc:
        raise RenderError(f"{target}: cannot write the picture: {exc}") from None
    return target


# ---- policy graphs ----------------------------------------------------------------------


@dataclass(frozen=True)
class GraphShape:
    """The part of a controller a drawing shows: nodes (ids or `TreeNode`s), their
    actions, edges (tail, head, observation indices) and the start node."""

    nodes: list[Any]
    actions: dict[Any, int]
    edges: list[tuple[Any, Any, tuple[int, ...]]]
    start: Any


def graph_shape(
    controller: PolicyGraph | PolicyTree, start: Any, reachable_only: bool = True
) -> GraphShape:
    """Nodes and merged edges of a controller (only those reachable from ``start``)."""
    nodes = controller_nodes(controller)
    actions: dict[Any, int] = {}
    successors: dict[Any, list[tuple[int, Any]]] = {}
    for node in nodes:
        found: list[tuple[int, Any]] = []
        if isinstance(controller, PolicyTree):
            left, row_id = int(node[0]), int(node[1])
            layer = controller.layers[left - 1]
            row = int(np.flatnonzero(layer.nodes == row_id)[0])
            actions[node] = int(layer.node_actions[row])
            below = controller.layers[left - 2] if left > 1 else None
            if below is not None:
                held = {int(n) for n in below.nodes}
                for z, nxt in enumerate(layer.successors[row]):
                    if int(nxt) != IMPOSSIBLE and int(nxt) in held:
                        found.append((z, TreeNode(left - 1, int(nxt))))
        else:
            row = int(np.flatnonzero(controller.nodes == node)[0])
            actions[node] = int(controller.node_actions[row])
            held_ids = {int(n) for n in controller.nodes}
            found.extend(
                (z, int(nxt))
                for z, nxt in enumerate(controller.successors[row])
                if int(nxt) != IMPOSSIBLE and int(nxt) in held_ids
            )
        successors[node] = found
    if reachable_only:
        order = [start]
        seen = {start}
        for node in order:
            for _, nxt in successors[node]:
                if nxt not in seen:
                    seen.add(nxt)
                    order.append(nxt)
        nodes = [n for n in nodes if n in seen]
    edges: list[tuple[Any, Any, tuple[int, ...]]] = []
    for node in nodes:
        merged: dict[Any, list[int]] = {}
        for z, nxt in successors[node]:
            merged.setdefault(nxt, []).append(z)
        edges.extend((node, nxt, tuple(zs)) for nxt, zs in merged.items())
    return GraphShape(nodes, {n: actions[n] for n in nodes}, edges, start)


def _node_label(node: Any) -> str:
    """How a node is named in pictures: its id, or id@steps-left for a tree node."""
    if isinstance(node, tuple):
        return f"{int(node[1])} ({int(node[0])} to go)"
    return str(int(node))


def policy_graph_dot(
    pomdp: Any,
    controller: PolicyGraph | PolicyTree,
    *,
    b0: np.ndarray | None = None,
    reachable_only: bool = True,
) -> str:
    """The Graphviz source of a controller: a node per controller node (labelled by its
    action and id), an edge per successor (labelled by its observations), an arrow from
    ``start`` into the start node (at ``b0``, default the model's start belief)."""
    start = controller.start_node(np.asarray(pomdp.start if b0 is None else b0, dtype=float))
    shape = graph_shape(controller, start, reachable_only)
    return _dot_source(pomdp, shape)


def _dot_source(pomdp: Any, shape: GraphShape) -> str:
    """The dot text of a graph shape (node names n0, n1, ... in node order)."""
    names = {node: f"n{i}" for i, node in enumerate(shape.nodes)}
    lines = [
        "digraph policy {",
        "  rankdir=TB; nodesep=0.5; ranksep=0.75;",
        f"  node [shape=box, fixedsize=true, width={NODE_WIDTH}, height={NODE_HEIGHT}, "
        "fontsize=11];",
        "  edge [fontsize=10];",
        '  start [shape=point, width=0.08, label=""];',
    ]
    for node in shape.nodes:
        action = pomdp.actions[shape.actions[node]]
        lines.append(f'  {names[node]} [label="{action}\\n{_node_label(node)}"];')
    lines.append(f"  start -> {names[shape.start]};")
    for tail, head, zs in shape.edges:
        label = ", ".join(pomdp.observations[z] for z in zs)
        lines.append(f'  {names[tail]} -> {names[head]} [label="{label}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def find_dot() -> str | None:
    """The Graphviz ``dot`` program on PATH, or None."""
    return shutil.which("dot")


@dataclass(frozen=True)
class GraphLayout:
    """Positions in inches: node centres, edge curves (cubic Bézier control points or a
    straight line), label positions, and the start arrow's tail."""

    centres: dict[Any, tuple[float, float]]
    curves: list[tuple[Any, Any, np.ndarray, tuple[float, float]]]
    start_tail: tuple[float, float]
    engine: str


def _dot_layout(shape: GraphShape, source: str, dot: str) -> GraphLayout:
    """Graphviz's layout of the graph, read from ``dot -Tplain``."""
    try:
        done = subprocess.run(
            [dot, "-Tplain"], input=source, capture_output=True, text=True, timeout=60, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise RenderError(f"could not run {dot}: {exc}") from None
    if done.returncode != 0:
        raise RenderError(f"{dot} failed: {done.stderr.strip()}")
    by_name = {f"n{i}": node for i, node in enumerate(shape.nodes)}
    centres: dict[Any, tuple[float, float]] = {}
    curves = []
    start_tail = (0.0, 0.0)
    for line in done.stdout.splitlines():
        parts = shlex.split(line)
        if not parts:
            continue
        if parts[0] == "node":
            x, y = float(parts[2]), float(parts[3])
            if parts[1] == "start":
                start_tail = (x, y)
            else:
                centres[by_name[parts[1]]] = (x, y)
        elif parts[0] == "edge" and parts[1] != "start":
            count = int(parts[3])
            points = np.array([float(v) for v in parts[4 : 4 + 2 * count]]).reshape(count, 2)
            rest = parts[4 + 2 * count :]
            label = (
                (float(rest[1]), float(rest[2])) if len(rest) >= 5 else tuple(points[count // 2])
            )
            curves.append((by_name[parts[1]], by_name[parts[2]], points, label))
    return GraphLayout(centres, curves, start_tail, "dot")


def _own_layout(shape: GraphShape) -> GraphLayout:
    """A layered layout without Graphviz: rows by distance from the start node, edges as
    arcs (loops for a node's own successor)."""
    depth = {shape.start: 0}
    order = [shape.start]
    for node in order:
        for tail, head, _ in shape.edges:
            if tail == node and head not in depth:
                depth[head] = depth[node] + 1
                order.append(head)
    for node in shape.nodes:  # unreachable nodes (all nodes drawn) go in a last row
        if node not in depth:
            depth[node] = max(depth.values()) + 1
            order.append(node)
    rows: dict[int, list[Any]] = {}
    for node in order:
        rows.setdefault(depth[node], []).append(node)
    gap_x, gap_y = NODE_WIDTH + 1.1, NODE_HEIGHT + 1.0
    widest = max(len(r) for r in rows.values())
    centres = {}
    for d, members in rows.items():
        offset = (widest - len(members)) * gap_x / 2
        for i, node in enumerate(members):
            centres[node] = (offset + i * gap_x + NODE_WIDTH, -d * gap_y)
    curves = []
    half_w, half_h = NODE_WIDTH / 2, NODE_HEIGHT / 2
    arrivals: dict[tuple[Any, str], int] = {}  # edges already ending on a node's side

    def arrive(node: Any, side: str) -> float:
        """A fresh offset for one more edge ending on this side of the node."""
        k = arrivals.get((node, side), 0)
        arrivals[(node, side)] = k + 1
        return (k % 2 * 2 - 1) * ((k + 1) // 2) * 0.16

    for tail, head, _ in shape.edges:
        (x0, y0), (x1, y1) = centres[tail], centres[head]
        if tail == head:  # a loop on the node's right side
            points = np.array(
                [(x0 + half_w, y0 + 0.3), (x0 + half_w + 0.9, y0 + 0.75),
                 (x0 + half_w + 0.9, y0 - 0.75), (x0 + half_w, y0 - 0.3)]
            )  # fmt: skip
            curves.append((tail, head, points, (x0 + half_w + 0.72, y0)))
            continue
        if y1 < y0:  # down a row or more: bottom of the tail to the top of the head
            lean = float(np.clip((x1 - x0) * 0.12, -half_w * 0.7, half_w * 0.7))
            begin = np.array([x0 + lean, y0 - half_h])
            finish = np.array([x1 + arrive(head, "top"), y1 + half_h])
            points = np.array(
                [begin, begin + (finish - begin) / 3, finish - (finish - begin) / 3, finish]
            )
            label = tuple((begin + finish) / 2)
        else:  # up or sideways: out of the tail's side, round the outside, into the head's
            side = -1.0 if x0 < x1 else 1.0  # round the outer side of the tail
            begin = np.array([x0 + side * half_w, y0 + 0.05])
            finish = np.array([x1 + side * half_w, y1 + 0.3 + arrive(head, f"side{side}")])
            if y1 == y0:
                finish = np.array([x1 - side * half_w, y1 + 0.3 + arrive(head, f"side{-side}")])
            rows_up = (y1 - y0) / gap_y
            out = side * (0.7 + 0.35 * rows_up)
            points = np.array(
                [begin, begin + np.array([out, 0.4 * (finish[1] - begin[1]) + 0.3]),
                 finish + np.array([out, -0.4 * (finish[1] - begin[1])]), finish]
            )  # fmt: skip
            # the label near the tail, clear of the rows the edge passes
            u = 0.25
            weights = ((1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u * u * (1 - u), u**3)
            label = tuple(sum(w * pt for w, pt in zip(weights, points, strict=True)))
        curves.append((tail, head, points, label))
    sx, sy = centres[shape.start]
    return GraphLayout(
        centres, curves, (sx - NODE_WIDTH * 0.9, sy + NODE_HEIGHT * 0.9), "matplotlib"
    )


def layout_policy_graph(pomdp: Any, shape: GraphShape, layout: str = "auto") -> GraphLayout:
    """Where the nodes and edges of a drawing go: Graphviz's layout ("dot", or "auto"
    when dot is installed) or this module's own ("matplotlib")."""
    if layout not in LAYOUTS:
        raise RenderError(f"unknown layout {layout!r} ({', '.join(LAYOUTS)})")
    dot = find_dot() if layout in ("auto", "dot") else None
    if layout == "dot" and dot is None:
        raise RenderError("Graphviz's dot is not installed (Debian: apt-get install graphviz)")
    if dot is None:
        return _own_layout(shape)
    return _dot_layout(shape, _dot_source(pomdp, shape), dot)


def _pie_states(beliefs: dict[Any, np.ndarray], n_states: int) -> list[int]:
    """The states shown by name: the MAX_NAMED_STATES with the most mass over the nodes."""
    known = [b for b in beliefs.values() if not np.isnan(b).any()]
    if not known:
        return list(range(min(n_states, MAX_NAMED_STATES)))
    mass = np.sum(known, axis=0)
    ranked = [int(s) for s in np.argsort(-mass, kind="stable") if mass[s] > 0]
    return sorted(ranked[:MAX_NAMED_STATES])


def pie_fractions(belief: np.ndarray, named: Sequence[int]) -> list[tuple[int | None, float]]:
    """A node's pie: (state, fraction) for each named state with mass, then (None, rest)
    for the other states; the fractions sum to 1 (empty for an unknown belief)."""
    b = np.asarray(belief, dtype=float)
    if np.isnan(b).any() or b.sum() <= 0:
        return []
    b = b / b.sum()
    slices: list[tuple[int | None, float]] = [(s, float(b[s])) for s in named if b[s] > 0]
    rest = 1.0 - sum(f for _, f in slices)
    if rest > 1e-12:
        slices.append((None, rest))
    return slices


def plot_policy_graph(
    pomdp: Any,
    controller: PolicyGraph | PolicyTree,
    *,
    beliefs: dict[Any, np.ndarray] | None = None,
    b0: np.ndarray | None = None,
    layout: str = "auto",
    reachable_only: bool = True,
    title: str | None = None,
) -> Figure:
    """The controller as a layered graph with a belief pie per node (``beliefs``: node ->
    belief, default `estimate_belief_for_nodes` by simulation). ``layout``: "dot"
    (Graphviz, RenderError when missing), "matplotlib", or "auto" (dot when installed)."""
    from atepomdp.pomdp.belief_space import estimate_belief_for_nodes

    start_belief = np.asarray(pomdp.start if b0 is None else b0, dtype=float)
    start = controller.start_node(start_belief)
    shape = graph_shape(controller, start, reachable_only)
    if beliefs is None:
        beliefs = estimate_belief_for_nodes(pomdp, controller, b0=start_belief)
    drawn = layout_policy_graph(pomdp, shape, layout)
    n_states = len(pomdp.states)
    named = _pie_states({n: beliefs[n] for n in shape.nodes if n in beliefs}, n_states)
    state_colour = dict(zip(named, state_colours(len(named)), strict=True))
    colours = action_colours(len(pomdp.actions))

    xs = [x for x, _ in drawn.centres.values()] + [drawn.start_tail[0]]
    ys = [y for _, y in drawn.centres.values()] + [drawn.start_tail[1]]
    for _, _, points, label in drawn.curves:
        xs += [*points[:, 0], label[0]]
        ys += [*points[:, 1], label[1]]
    margin = 0.9
    x_low, x_high = min(xs) - NODE_WIDTH / 2 - margin, max(xs) + NODE_WIDTH / 2 + margin
    y_low, y_high = min(ys) - NODE_HEIGHT / 2 - 0.3, max(ys) + NODE_HEIGHT / 2 + 0.3
    width, height = x_high - x_low, y_high - y_low
    legend_rows = math.ceil((len(named) + (1 if n_states > len(named) else 0)) / 4) + math.ceil(
        len({a for a in shape.actions.values()}) / 4
    )
    legend_height = 0.35 * legend_rows + 0.6
    scale = min(1.0, 24.0 / max(width, 1e-9), 24.0 / max(height, 1e-9))
    fig = _figure(max(6.0, width * scale), height * scale + legend_height + 0.6)
    top = 1 - 0.6 / fig.get_figheight()
    bottom = legend_height / fig.get_figheight()
    ax = fig.add_axes((0.0, bottom, 1.0, top - bottom))
    ax.set_xlim(x_low, x_high)
    ax.set_ylim(y_low, y_high)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()

    def pie_centre(node: Any) -> tuple[float, float]:
        x, y = drawn.centres[node]
        return x, y + 0.17

    for tail, head, points, label in drawn.curves:
        codes = [CurvePath.MOVETO] + [CurvePath.CURVE4] * (len(points) - 1)
        if (len(points) - 1) % 3:
            codes = [CurvePath.MOVETO] + [CurvePath.LINETO] * (len(points) - 1)
        arrow = FancyArrowPatch(
            path=CurvePath(points, codes),
            arrowstyle="-|>",
            mutation_scale=14,
            color="#444444",
            linewidth=1.2,
            zorder=1,
        )
        ax.add_patch(arrow)
        zs = next(z for t, h, z in shape.edges if t == tail and h == head)
        ax.text(
            *label,
            ", ".join(pomdp.observations[z] for z in zs),
            ha="center",
            va="center",
            fontsize=8,
            zorder=4,
            bbox={
                "boxstyle": "round,pad=0.15",
                "facecolor": "white",
                "edgecolor": "none",
                "alpha": 0.9,
            },
        )
    sx, sy = pie_centre(start)
    tx, ty = drawn.start_tail
    towards = np.array([sx - tx, sy - ty])
    tip = np.array([sx, sy]) - towards / (np.linalg.norm(towards) or 1.0) * PIE_RADIUS * 1.08
    ax.add_patch(
        FancyArrowPatch(
            (tx, ty),
            tuple(tip),
            arrowstyle="-|>",
            mutation_scale=14,
            color="black",
            linewidth=1.5,
            shrinkA=0,
            shrinkB=0,
            zorder=2,
        )
    )
    ax.text(tx, ty, "start ", ha="right", va="center", fontsize=9, fontweight="bold")
    for node in shape.nodes:
        cx, cy = pie_centre(node)
        action = shape.actions[node]
        belief = beliefs.get(node, np.full(n_states, np.nan))
        slices = pie_fractions(belief, named)
        if not slices:
            ax.add_patch(
                Circle((cx, cy), PIE_RADIUS, facecolor=UNKNOWN_COLOUR, edgecolor="none", zorder=3)
            )
            ax.text(
                cx,
                cy,
                "not\nreached",
                ha="center",
                va="center",
                fontsize=7,
                color="#666666",
                zorder=5,
            )
        angle = 90.0
        for s, fraction in slices:
            sweep = 360.0 * fraction
            colour = OTHER_COLOUR if s is None else state_colour[s]
            ax.add_patch(
                Wedge(
                    (cx, cy),
                    PIE_RADIUS,
                    angle,
                    angle + sweep,
                    facecolor=colour,
                    edgecolor="white",
                    linewidth=0.5,
                    zorder=3,
                )
            )
            angle += sweep
        ax.add_patch(
            Circle(
                (cx, cy),
                PIE_RADIUS,
                facecolor="none",
                edgecolor=colours[action],
                linewidth=3.0,
                zorder=4,
            )
        )
        ax.text(
            cx,
            cy - PIE_RADIUS - 0.1,
            pomdp.actions[action],
            ha="center",
            va="top",
            fontsize=9,
            fontweight="bold",
            color="black",
            zorder=5,
        )
        ax.text(
            cx,
            cy - PIE_RADIUS - 0.36,
            f"node {_node_label(node)}",
            ha="center",
            va="top",
            fontsize=7,
            color="#555555",
            zorder=5,
        )
    state_handles = [Patch(facecolor=state_colour[s], label=pomdp.states[s]) for s in named]
    if n_states > len(named):
        state_handles.append(Patch(facecolor=OTHER_COLOUR, label="other states"))
    used = sorted(set(shape.actions.values()))
    action_handles = [
        Patch(facecolor="white", edgecolor=colours[a], linewidth=3, label=pomdp.actions[a])
        for a in used
    ]
    legends: list[tuple[list[Patch], str, Literal["lower left", "lower right"], float]] = [
        (state_handles, "belief (pie)", "lower left", 0.0),
        (action_handles, "action (outline)", "lower right", 1.0),
    ]
    for handles, heading, corner, x in legends:
        fig.legend(
            handles=handles,
            title=heading,
            loc=corner,
            ncols=min(4, len(handles)),
            fontsize=8,
            title_fontsize=8,
            frameon=False,
            bbox_to_anchor=(x, 0.0),
        )
    kind = (
        f"policy tree, horizon {controller.horizon}"
        if isinstance(controller, PolicyTree)
        else "policy graph"
    )
    total = len(controller_nodes(controller))
    if len(shape.nodes) < total:
        counted = f"the {len(shape.nodes)} of {total} nodes reachable from the start belief"
    else:
        counted = f"{total} nodes"
    fig.suptitle(
        title or f"{kind}: {counted} ({drawn.engine} layout)",
        fontsize=11,
        y=1 - 0.15 / fig.get_figheight(),
        va="top",
    )
    return fig


# ---- value functions and belief spaces --------------------------------------------------


def _chosen_states(pomdp: Any, states: Sequence[int | str] | None, limit: int = 4) -> list[int]:
    """The states a projection shows: the given ones, else those with the most start
    belief (then the first ones), at most ``limit``."""
    names = list(pomdp.states)
    if states is not None:
        chosen = []
        for s in states:
            if isinstance(s, str):
                if s not in names:
                    raise RenderError(f"no state named {s!r}")
                chosen.append(names.index(s))
            else:
                if not 0 <= int(s) < len(names):
                    raise RenderError(f"state index {s} out of range")
                chosen.append(int(s))
        if len(set(chosen)) != len(chosen) or len(chosen) < 2:
            raise RenderError("choose at least two different states")
        return chosen
    start = np.asarray(pomdp.start, dtype=float)
    ranked = [int(s) for s in np.argsort(-start, kind="stable")]
    return sorted(ranked[: min(limit, len(names))])


def _simplex_xy(beliefs: np.ndarray) -> np.ndarray:
    """Barycentric (N, 3) beliefs to 2-D points of an equilateral triangle (corner 0 at the
    bottom left, 1 at the bottom right, 2 at the top)."""
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, math.sqrt(3) / 2]])
    points: np.ndarray = np.asarray(beliefs, dtype=float) @ corners
    return points


def _simplex_frame(ax: Any, labels: Sequence[str]) -> None:
    """The triangle's outline and its corners' names."""
    corners = _simplex_xy(np.eye(3))
    ax.plot(*np.vstack([corners, corners[:1]]).T, color="black", linewidth=1)
    offsets = [
        (-0.03, -0.05, "right", "top"),
        (0.03, -0.05, "left", "top"),
        (0, 0.04, "center", "bottom"),
    ]
    for (x, y), label, (dx, dy, ha, va) in zip(corners, labels, offsets, strict=True):
        ax.text(x + dx, y + dy, label, ha=ha, va=va, fontsize=9, fontweight="bold")
    ax.set_xlim(-0.25, 1.25)
    ax.set_ylim(-0.15, math.sqrt(3) / 2 + 0.12)
    ax.set_aspect("equal")
    ax.set_axis_off()


def _action_legend(fig: Figure, pomdp: Any, used: Sequence[int], colours: list[Any]) -> None:
    """A legend of the actions' colours under the plot."""
    handles = [Patch(facecolor=colours[a], label=pomdp.actions[a]) for a in sorted(set(used))]
    fig.legend(
        handles=handles,
        title="best action",
        loc="lower center",
        ncols=min(5, len(handles)),
        fontsize=8,
        title_fontsize=8,
        frameon=False,
    )


def _envelope(
    ax: Any, xs: np.ndarray, beliefs: np.ndarray, policy: Any, colours: list[Any]
) -> list[int]:
    """The value function along a 1-D slice, each stretch in its best action's colour;
    returns the actions seen."""
    values = np.asarray(policy.value(beliefs))
    actions = np.asarray(policy.action(beliefs))
    for a in np.unique(actions):
        y = np.where(actions == a, values, np.nan)
        ax.plot(xs, y, color=colours[int(a)], linewidth=2.5, solid_capstyle="butt")
    return [int(a) for a in np.unique(actions)]


def plot_value_function(
    pomdp: Any,
    policy: Any,
    *,
    states: Sequence[int | str] | None = None,
    resolution: int = 201,
    title: str | None = None,
) -> Figure:
    """The value function V(b) of an alpha-vector policy (see the module's doc).

    ``states`` chooses the projection of a model with more than three states: two
    states give one slice, three a simplex slice, more one slice per pair."""
    n_states = len(pomdp.states)
    vectors = np.asarray(policy.vectors)
    colours = action_colours(len(pomdp.actions))
    chosen = (
        list(range(n_states)) if n_states <= 3 and states is None else _chosen_states(pomdp, states)
    )
    if len(chosen) == 2:
        i, j = chosen
        fig = _figure(7.5, 5.2)
        ax = fig.add_axes((0.11, 0.24, 0.85, 0.66))
        xs = np.linspace(0.0, 1.0, resolution)
        beliefs = np.zeros((resolution, n_states))
        beliefs[:, i], beliefs[:, j] = 1.0 - xs, xs
        for k, vector in enumerate(vectors):
            a = int(policy.actions[k])
            ax.plot(xs, beliefs @ vector, color=colours[a], linewidth=0.8, alpha=0.45)
        used = _envelope(ax, xs, beliefs, policy, colours)
        ax.set_xlabel(
            f"b({pomdp.states[j]})   [left: all {pomdp.states[i]}, right: all {pomdp.states[j]}]"
        )
        ax.set_ylabel("V(b)")
        ax.set_xlim(0, 1)
        ax.grid(alpha=0.3)
        note = "" if n_states == 2 else f" (slice: the other {n_states - 2} states at 0)"
        ax.set_title(
            title or f"value function: {len(vectors)} vectors (thin), V(b) (thick){note}",
            fontsize=10,
        )
        _action_legend(fig, pomdp, used, colours)
        return fig
    if len(chosen) == 3:
        fig = _figure(7.0, 7.0)
        ax = fig.add_axes((0.02, 0.14, 0.96, 0.8))
        height = math.sqrt(3) / 2
        xs, ys = np.meshgrid(np.linspace(0, 1, 361), np.linspace(0, height, 313))
        top = ys / height  # barycentric coordinates of each pixel
        right = xs - top / 2
        grid = np.stack([1 - right - top, right, top], axis=-1)
        inside = np.all(grid >= -1e-9, axis=-1)
        beliefs = np.zeros((int(inside.sum()), n_states))
        beliefs[:, chosen] = np.clip(grid[inside], 0, 1) / np.clip(grid[inside], 0, 1).sum(
            axis=1, keepdims=True
        )
        values = np.asarray(policy.value(beliefs))
        actions = np.asarray(policy.action(beliefs))
        low, high = float(values.min()), float(values.max())
        shade = (values - low) / (high - low) if high > low else np.ones_like(values)
        strength = 0.55 + 0.45 * shade[:, None]  # paler towards the lowest value
        image = np.zeros((*xs.shape, 4))
        pixels = np.array([colours[int(a)] for a in actions])
        pixels[:, :3] = pixels[:, :3] * strength + (1 - strength)
        image[inside] = pixels
        ax.imshow(image, origin="lower", extent=(0, 1, 0, height), interpolation="nearest")
        if high > low:
            field = np.full(xs.shape, np.nan)
            field[inside] = values
            contours = ax.contour(
                xs, ys, field, levels=6, colors="black", linewidths=0.6, alpha=0.6
            )
            ax.clabel(contours, fontsize=7, fmt="%.3g")
        _simplex_frame(ax, [pomdp.states[s] for s in chosen])
        note = "" if n_states == 3 else f" (slice: the other {n_states - 3} states at 0)"
        ax.set_title(
            title or f"value function: best action (colour), V(b) (contours, paler = lower){note}",
            fontsize=10,
        )
        _action_legend(fig, pomdp, [int(a) for a in np.unique(actions)], colours)
        return fig
    pairs = list(itertools.combinations(chosen, 2))
    cols = min(3, len(pairs))
    rows = math.ceil(len(pairs) / cols)
    fig = _figure(4.2 * cols, 3.4 * rows + 1.0)
    axes = fig.subplots(rows, cols, squeeze=False)
    xs = np.linspace(0.0, 1.0, resolution)
    used_anywhere: set[int] = set()
    for ax, (i, j) in zip(axes.flat, pairs, strict=False):
        beliefs = np.zeros((resolution, n_states))
        beliefs[:, i], beliefs[:, j] = 1.0 - xs, xs
        used_anywhere.update(_envelope(ax, xs, beliefs, policy, colours))
        ax.set_title(f"{pomdp.states[i]} → {pomdp.states[j]}", fontsize=9)
        ax.set_xlabel(f"b({pomdp.states[j]})", fontsize=8)
        ax.set_ylabel("V(b)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(pairs) :]:
        ax.set_visible(False)
    fig.suptitle(
        title or f"value function between pairs of states ({n_states} states, the rest at 0)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    _action_legend(fig, pomdp, sorted(used_anywhere), colours)
    return fig


def plot_belief_space(
    pomdp: Any,
    beliefs: np.ndarray,
    *,
    policy: Any | None = None,
    trajectories: Sequence[np.ndarray] = (),
    states: Sequence[int | str] | None = None,
    title: str | None = None,
) -> Figure:
    """Belief samples (coloured by ``policy``'s best action when given) and belief
    trajectories: on b(s) for two states, on the simplex for three, and for more on the
    plane of each pair of the chosen states."""
    beliefs = np.atleast_2d(np.asarray(beliefs, dtype=float))
    n_states = len(pomdp.states)
    if beliefs.shape[1] != n_states:
        raise RenderError(f"beliefs have {beliefs.shape[1]} values, the model {n_states} states")
    colours = action_colours(len(pomdp.actions))
    if policy is not None:
        actions = np.asarray(policy.action(beliefs)).reshape(-1)
        point_colours = [colours[int(a)] for a in actions]
        used = [int(a) for a in np.unique(actions)]
    else:
        point_colours = ["#1f77b4"] * len(beliefs)
        used = []
    path_colour = "#222222"
    chosen = (
        list(range(n_states)) if n_states <= 3 and states is None else _chosen_states(pomdp, states)
    )
    label = f"{len(beliefs)} beliefs" + (", coloured by best action" if policy is not None else "")
    if trajectories:
        label += f"; {len(trajectories)} trajectories (lines, from ○ to ●)"
    if len(chosen) == 2:
        i, j = chosen
        fig = _figure(7.5, 4.8)
        ax = fig.add_axes((0.1, 0.25, 0.86, 0.62))
        jitter = np.random.default_rng(0).uniform(-0.35, 0.35, len(beliefs))
        ax.scatter(beliefs[:, j], jitter, c=point_colours, s=14, alpha=0.8, linewidths=0)
        for k, path in enumerate(trajectories):
            y = 1.0 + 0.4 * k + np.linspace(0, 0.3, len(path))
            ax.plot(path[:, j], y, color=path_colour, linewidth=1, marker=".", markersize=4)
            ax.plot(path[0, j], y[0], "o", mfc="white", mec=path_colour)
            ax.plot(path[-1, j], y[-1], "o", color=path_colour)
        ticks = [0.0] + [1.15 + 0.4 * k for k in range(len(trajectories))]
        names = ["samples"] + [f"trajectory {k + 1}" for k in range(len(trajectories))]
        ax.set_yticks(ticks, names, fontsize=8)
        ax.set_xlim(-0.02, 1.02)
        ax.set_xlabel(
            f"b({pomdp.states[j]})   [left: all {pomdp.states[i]}, right: all {pomdp.states[j]}]"
        )
    elif len(chosen) == 3:
        fig = _figure(7.0, 7.0)
        ax = fig.add_axes((0.02, 0.14, 0.96, 0.8))
        part = beliefs[:, chosen]
        keep = part.sum(axis=1) > 1e-12
        xy = _simplex_xy(part[keep] / part[keep].sum(axis=1, keepdims=True))
        ax.scatter(
            xy[:, 0],
            xy[:, 1],
            c=[c for c, k in zip(point_colours, keep, strict=True) if k],
            s=14,
            alpha=0.8,
            linewidths=0,
        )
        for path in trajectories:
            sub = path[:, chosen]
            ok = sub.sum(axis=1) > 1e-12
            pts = _simplex_xy(sub[ok] / sub[ok].sum(axis=1, keepdims=True))
            ax.plot(pts[:, 0], pts[:, 1], color=path_colour, linewidth=1, marker=".", markersize=4)
            if len(pts):
                ax.plot(*pts[0], "o", mfc="white", mec=path_colour)
                ax.plot(*pts[-1], "o", color=path_colour)
        _simplex_frame(ax, [pomdp.states[s] for s in chosen])
        if n_states > 3:
            label += f" (normalised over these 3 of {n_states} states)"
    else:
        pairs = list(itertools.combinations(chosen, 2))
        cols = min(3, len(pairs))
        rows = math.ceil(len(pairs) / cols)
        fig = _figure(4.0 * cols, 3.8 * rows + 1.0)
        axes = fig.subplots(rows, cols, squeeze=False)
        for ax, (i, j) in zip(axes.flat, pairs, strict=False):
            ax.fill([0, 1, 0], [0, 0, 1], color="#f3f3f3", zorder=0)
            ax.scatter(beliefs[:, i], beliefs[:, j], c=point_colours, s=10, alpha=0.8, linewidths=0)
            for path in trajectories:
                ax.plot(
                    path[:, i],
                    path[:, j],
                    color=path_colour,
                    linewidth=0.8,
                    marker=".",
                    markersize=3,
                )
                ax.plot(path[0, i], path[0, j], "o", mfc="white", mec=path_colour, markersize=4)
                ax.plot(path[-1, i], path[-1, j], "o", color=path_colour, markersize=4)
            ax.set_xlabel(f"b({pomdp.states[i]})", fontsize=8)
            ax.set_ylabel(f"b({pomdp.states[j]})", fontsize=8)
            ax.set_xlim(-0.03, 1.03)
            ax.set_ylim(-0.03, 1.03)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
        for ax in axes.flat[len(pairs) :]:
            ax.set_visible(False)
        fig.tight_layout(rect=(0, 0.1, 1, 0.94))
    fig.suptitle(title or f"belief space: {label}", fontsize=10)
    if used:
        _action_legend(fig, pomdp, used, colours)
    return fig
