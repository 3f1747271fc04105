"""The simulation's tidy frames and their summaries (mean and σ as in tables 4.1–4.12).

The episode frame has one row per episode and teammate: ``tasks``, ``thinking``,
``acting``, ``warning``, ``idle`` steps of that teammate, the episode's ``total_time``,
``collisions``, ``resets`` and ``uncertain`` (task actions an ATE robot took before its
belief made them certainly right; repeated on each of its rows), and ``completed``, the
tasks that teammate completed in order. σ is the population standard deviation (ddof = 0), which
is what the dissertation's tables show (e.g. 2.15 ± 0.36 over 20 episodes is p = 0.15).
"""

from __future__ import annotations

from typing import Any

import pandas as pd

EPISODE_COLUMNS: tuple[str, ...] = (
    "episode",
    "teammate",
    "role",
    "tasks",
    "thinking",
    "acting",
    "warning",
    "idle",
    "total_time",
    "collisions",
    "resets",
    "uncertain",
    "completed",
)

#: (row label, column, per teammate?) in the order of the dissertation's tables
METRICS: tuple[tuple[str, str, bool], ...] = (
    ("Tasks Completed", "tasks", True),
    ("Thinking Time", "thinking", True),
    ("Acting Time", "acting", True),
    ("Warning Time", "warning", True),
    ("Total Time", "total_time", False),
    ("Collisions", "collisions", False),
    ("Resets", "resets", False),
    ("Uncertain indications", "uncertain", False),
)


def episode_frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The per-episode, per-teammate rows as a frame with the standard columns first."""
    frame = pd.DataFrame(rows)
    first = [c for c in EPISODE_COLUMNS if c in frame.columns]
    return frame[first + [c for c in frame.columns if c not in first]]


def summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Metrics × (mean, σ) by teammate; episode-level metrics under the first teammate."""
    teammates = list(dict.fromkeys(frame["teammate"]))
    rows = []
    for label, column, per_teammate in METRICS:
        for stat in ("mean", "σ"):
            row: dict[str, object] = {"metric": label, "stat": stat}
            for i, mate in enumerate(teammates):
                if not per_teammate and i > 0:
                    row[mate] = None
                    continue
                values = frame.loc[frame["teammate"] == mate, column].astype(float)
                row[mate] = values.mean() if stat == "mean" else values.std(ddof=0)
            rows.append(row)
    return pd.DataFrame(rows).set_index(["metric", "stat"])


def format_summary(table: pd.DataFrame, title: str = "") -> str:
    """The summary as aligned text, two decimals, blanks where a metric is per episode."""
    text = table.to_string(
        float_format=lambda v: f"{v:.2f}", na_rep="", index_names=False, sparsify=True
    )
    return f"{title}\n{text}" if title else text
