"""Our tables beside the dissertation's: each cell `ours (dissertation)`."""

from __future__ import annotations

import pandas as pd

from atepomdp.report.tables import METRICS, STATISTICS, group_label, teammate_label

METRIC_NAMES = dict(METRICS)
STAT_NAMES = dict(STATISTICS)


def dissertation_table(tables: pd.DataFrame, layout: str, order: str) -> pd.DataFrame:
    """One transcribed dissertation table in the shape of `results_table` (NaN where N/A)."""
    part = tables[(tables["layout"] == layout) & (tables["order"] == order)].copy()
    cells: dict[tuple[str, str, str, str], float] = {}
    mates: dict[str, list[str]] = {}
    for row in part.itertuples(index=False):
        group = group_label(row.team, row.belief)
        if row.teammate:
            mates.setdefault(group, [])
            if teammate_label(row.teammate) not in mates[group]:
                mates[group].append(teammate_label(row.teammate))
        cells[(group, row.teammate, row.metric, row.statistic)] = row.value
    columns, data = [], {}
    for group, names in mates.items():
        for i, mate in enumerate(names):
            columns.append((group, mate))
            values = []
            for metric, _ in METRICS:
                for stat, _ in STATISTICS:
                    if metric in ("total_time", "collisions"):
                        values.append(cells.get((group, "", metric, stat)) if i == 0 else None)
                    else:
                        values.append(cells.get((group, mate.lower(), metric, stat)))
            data[(group, mate)] = values
    index = pd.MultiIndex.from_tuples(
        [(label, s) for _, label in METRICS for _, s in STATISTICS], names=["metric", "statistic"]
    )
    frame = pd.DataFrame(data, index=index, dtype=float)
    frame.columns = pd.MultiIndex.from_tuples(columns, names=["team", "teammate"])
    return frame


def side_by_side_markdown(ours: pd.DataFrame, theirs: pd.DataFrame, title: str) -> str:
    """A Markdown table of our numbers with the dissertation's in parentheses."""
    columns = [c for c in ours.columns if c in theirs.columns]
    head = ["Metric", ""] + [f"{team}<br>{mate}" for team, mate in columns]
    lines = [
        f"**{title}** — ours (dissertation)",
        "",
        "| " + " | ".join(head) + " |",
        "|---|---|" + "---:|" * len(columns),
    ]
    for metric, stat in ours.index:
        cells = []
        for column in columns:
            a, b = ours.loc[(metric, stat), column], theirs.loc[(metric, stat), column]
            if pd.isna(a) and pd.isna(b):
                first = next(m for t, m in columns if t == column[0])
                cells.append("" if column[1] != first else "N/A")
            else:
                cells.append(f"{_num(a)} ({_num(b)})")
        lines.append("| " + " | ".join([metric if stat == "mean" else "", stat, *cells]) + " |")
    return "\n".join(lines) + "\n"


def _num(value: float) -> str:
    """Two decimals, or N/A."""
    return "N/A" if pd.isna(value) else f"{value:.2f}"
