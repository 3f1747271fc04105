"""The chapter's figures as PNG: average total time per team, total time against cost c.

Average total time (figures 4.4, 4.6–4.8, 4.10): one bar per team with its σ, the
layout's average over the dissertation's teams as a red line, as in the dissertation;
the full-model teams' bars are hatched and left out of the average. Collision
cost (figures 4.11–4.16): per team eq. 4.1's line from the c = 1 experiment, completion
time + c × collisions, linear in c as the dissertation's figures are (solid, markers;
squares for the full-model teams), and the mean total time re-simulated at each c as a
second line (dashed, same colour).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from atepomdp import _io
from atepomdp.experiment.sweep import team_episodes
from atepomdp.report.data import COST_FIGURES, TOTAL_TIME_FIGURES
from atepomdp.simulation import teams
from atepomdp.simulation.teams import groups
from atepomdp.simulation.world import ORDERS

METADATA = {"Software": None}  # no version string: the same figure gives the same bytes


def _orders_present(frame: pd.DataFrame, layout: str) -> list[str]:
    """The orders this layout was run in, in the canonical order."""
    present = set(frame.loc[frame["layout"] == layout, "order"])
    return [o for o in ORDERS if o in present]


def total_time_figure(results: pd.DataFrame, layout: str, path: Path) -> Path:
    """Bars of each team's mean total time (± σ) per order, with the average as a red line."""
    episodes = team_episodes(results[results["layout"] == layout])
    orders = _orders_present(episodes, layout)
    bars = max(len(groups(o)) for o in orders)
    width = max(6.5, 0.75 * bars + 1.5)
    fig, axes = plt.subplots(1, len(orders), figsize=(width * len(orders), 4.8), squeeze=False)
    for ax, order in zip(axes[0], orders, strict=True):
        part = episodes[episodes["order"] == order]
        runs_of = dict(iter(part.groupby(["team", "belief"], sort=False)))
        names, means, sds, colours, hatches = [], [], [], [], []
        for name, belief in groups(order):
            runs = runs_of.get((name, belief))
            if runs is None or runs.empty:
                continue
            team = teams.get(name)
            names.append(team.group_label(belief).replace(" b_", "\nb_"))
            means.append(float(runs["total_time"].mean()))
            sds.append(float(runs["total_time"].std(ddof=0)))
            colours.append(team.colours[belief])
            hatches.append("//" if team.full else "")
        xs = range(len(names))
        drawn = ax.bar(
            xs, means, yerr=sds, color=colours, capsize=4, edgecolor="black", linewidth=0.5
        )
        for bar, hatch in zip(drawn, hatches, strict=True):
            bar.set_hatch(hatch)
        for x, m in zip(xs, means, strict=True):
            ax.text(
                x,
                m / 2,
                f"{m:.2f}",
                ha="center",
                va="center",
                color="white",
                fontsize=8,
                fontweight="bold",
            )
        theirs = [m for m, h in zip(means, hatches, strict=True) if not h] or means
        average = sum(theirs) / len(theirs)
        ax.axhline(average, color="red", linewidth=1.5, label=f"average {average:.2f}")
        ax.set_xticks(list(xs), names, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("average total time (time steps)")
        ax.set_title(f"{order} order")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(
        f"Figure {TOTAL_TIME_FIGURES.get(layout, '')}: {layout} gridworld, "
        "average total time per episode"
    )
    fig.tight_layout()
    return _save(fig, path)


def cost_figure(curves: pd.DataFrame, lines: pd.DataFrame, layout: str, path: Path) -> Path:
    """Mean total time against collision cost c per order: re-simulated and eq. 4.1."""
    orders = _orders_present(curves, layout)
    fig, axes = plt.subplots(1, len(orders), figsize=(6.5 * len(orders), 5.6), squeeze=False)
    simulated, equation = _by_team(curves, layout), _by_team(lines, layout)
    for ax, order in zip(axes[0], orders, strict=True):
        for name, belief in groups(order):
            sim = simulated.get((order, name, belief))
            eq = equation.get((order, name, belief))
            if sim is None or sim.empty:
                continue
            team = teams.get(name)
            colour = team.colours[belief]
            label = team.group_label(belief)
            if eq is not None and not eq.empty:
                ax.plot(
                    eq["collision_cost"],
                    eq["total_time"],
                    "s-" if team.full else "o-",
                    color=colour,
                    markersize=3.5,
                    linewidth=1.4,
                    label=label,
                )
            ax.plot(
                sim["collision_cost"],
                sim["total_time"],
                "--",
                color=colour,
                linewidth=1.0,
                alpha=0.8,
            )
        ax.set_xlabel("collision cost c (time steps per warning)")
        ax.set_ylabel("average total time (time steps)")
        ax.set_title(f"{order} order")
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    handles += [
        Line2D([], [], color="black", marker="o", markersize=3.5, linewidth=1.4),
        Line2D([], [], color="black", linestyle="--", linewidth=1.0),
    ]
    labels += ["eq. 4.1: completion + c × collisions (c = 1 runs)", "re-simulated at each c"]
    fig.legend(
        handles,
        labels,
        loc="lower center",
        ncol=4,
        fontsize=8,
        title="solid with dots: eq. 4.1 (the dissertation's figures);  dashed: re-simulated",
        title_fontsize=8,
        frameon=False,
    )
    fig.suptitle(
        f"Figure {COST_FIGURES.get(layout, '')}: {layout} gridworld, "
        "total time against collision cost (None: upper bound, Human: lower bound)"
    )
    fig.tight_layout(rect=(0, 0.11, 1, 1))
    return _save(fig, path)


def _by_team(frame: pd.DataFrame, layout: str) -> dict[tuple[str, str, str], pd.DataFrame]:
    """One layout's rows of a sweep frame per (order, team, belief), by increasing cost."""
    part = frame[frame["layout"] == layout]
    return {
        (str(order), str(team), str(belief)): rows.sort_values("collision_cost")
        for (order, team, belief), rows in part.groupby(["order", "team", "belief"], sort=False)
    }


def _save(fig: Figure, path: Path) -> Path:
    """Write a figure as PNG atomically (`atepomdp._io`), so no half-written file remains.

    Its `tight_layout` is already applied: with the layout engine cleared, savefig draws
    once instead of first drawing the figure without output for a layout to apply."""
    fig.set_layout_engine(None)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        return _io.write_png(path, fig, dpi=110, metadata=METADATA)
    finally:
        plt.close(fig)


def fidelity_figure(cells: pd.DataFrame, path: Path, episodes: int) -> Path:
    """A heat map of every cell's z-score: one row per dissertation table, one column per
    team and metric (white: within ±2, the colour saturates at ±5; grey: no such cell)."""
    columns: list[tuple[str, str, str]] = []
    for name, belief in groups("random"):
        if teams.get(name).full:
            continue
        metrics = ["total_time"] + (["collisions", "thinking"] if teams.get(name).has_robot else [])
        columns += [(name, belief, metric) for metric in metrics]
    tables = list(dict.fromkeys(zip(cells["table"], cells["layout"], cells["order"], strict=True)))
    tables.sort(key=lambda t: [int(p) for p in t[0].split(".")])
    grid = np.full((len(tables), len(columns)), np.nan)
    for row in cells.itertuples(index=False):
        i = tables.index((row.table, row.layout, row.order))
        key = (row.team, row.belief, row.metric)
        if key in columns:
            grid[i, columns.index(key)] = row.z
    fig, ax = plt.subplots(figsize=(1.0 + 0.62 * len(columns), 1.6 + 0.42 * len(tables)))
    shown = np.clip(grid, -5, 5)
    cmap = plt.get_cmap("RdBu_r").with_extremes(bad="#dddddd")
    image = ax.imshow(np.ma.masked_invalid(shown), cmap=cmap, vmin=-5, vmax=5, aspect="auto")
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            z = grid[i, j]
            if np.isnan(z):
                continue
            text = ("+∞" if z > 0 else "−∞") if np.isinf(z) else f"{z:+.1f}"
            strong = abs(z) > 3.5
            ax.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize=6.5,
                color="white" if strong else "black",
                fontweight="bold" if abs(z) > 2 else None,
            )
    labels = [
        f"{teams.get(n).group_label(b).replace('ATE-POMDP ', '')}\n{_METRIC_WORDS[m]}"
        for n, b, m in columns
    ]
    ax.set_xticks(range(len(columns)), labels, rotation=90, fontsize=7)
    ax.set_yticks(
        range(len(tables)), [f"{t} {layout} {order}" for t, layout, order in tables], fontsize=7.5
    )
    fig.colorbar(image, ax=ax, fraction=0.025, pad=0.01, label="z (ours − dissertation) / SE")
    ax.set_title(
        f"z-scores of every cell against the dissertation's tables ({episodes} episodes per "
        "configuration, SE from both sides' σ)",
        fontsize=9,
    )
    fig.tight_layout()
    return _save(fig, path)


_METRIC_WORDS = {"total_time": "total", "collisions": "collisions", "thinking": "thinking"}
