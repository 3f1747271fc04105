"""The dissertation's own numbers: its transcribed tables 4.1–4.12, in long form and in the
shape of our tables, and how it numbers its tables and figures."""

from __future__ import annotations

from importlib import resources

import pandas as pd

from atepomdp.report.tables import STATISTICS, TABLE_METRICS, group_label, teammate_label

#: (layout, order) -> the number of the dissertation's table
DISSERTATION_TABLES = {
    ("sample", "random"): "4.1",
    ("sample", "arranged"): "4.2",
    ("5x5a", "random"): "4.3",
    ("5x5b", "random"): "4.4",
    ("5x5c", "random"): "4.5",
    ("5x5a", "arranged"): "4.6",
    ("5x5b", "arranged"): "4.7",
    ("5x5c", "arranged"): "4.8",
    ("6x6", "random"): "4.9",
    ("7x7", "random"): "4.10",
    ("6x6", "arranged"): "4.11",
    ("7x7", "arranged"): "4.12",
}
#: layout -> the number of its figure of average total times, and of total time against c
TOTAL_TIME_FIGURES: dict[str, str] = {
    "sample": "4.4",
    "5x5a": "4.6",
    "5x5b": "4.7",
    "5x5c": "4.8",
    "6x6": "4.10",
    "7x7": "4.10",
}
COST_FIGURES: dict[str, str] = {
    "sample": "4.11",
    "5x5a": "4.12",
    "5x5b": "4.13",
    "5x5c": "4.14",
    "6x6": "4.15",
    "7x7": "4.16",
}


def load_dissertation_tables() -> pd.DataFrame:
    """The transcribed tables 4.1–4.12 (atepomdp/data/dissertation_tables.csv), long form."""
    text = resources.files("atepomdp.data").joinpath("dissertation_tables.csv")
    with resources.as_file(text) as path:
        frame = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False)
    frame["value"] = pd.to_numeric(frame["value"].replace("", None))
    return frame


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
            for metric, _ in TABLE_METRICS:
                for stat, _ in STATISTICS:
                    if metric in ("total_time", "collisions"):
                        values.append(cells.get((group, "", metric, stat)) if i == 0 else None)
                    else:
                        values.append(cells.get((group, mate.lower(), metric, stat)))
            data[(group, mate)] = values
    index = pd.MultiIndex.from_tuples(
        [(label, s) for _, label in TABLE_METRICS for _, s in STATISTICS],
        names=["metric", "statistic"],
    )
    frame = pd.DataFrame(data, index=index, dtype=float)
    frame.columns = pd.MultiIndex.from_tuples(columns, names=["team", "teammate"])
    return frame
