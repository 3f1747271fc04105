"""How closely this reproduction matches the dissertation's tables, cell by cell.

A *cell* is one mean of tables 4.1–4.12 that the teams' rules decide: the total time of
every team, and the collisions and the robot's thinking time of every robot team (204
cells; None and Human have no robot and never collide). Each is compared with ours by
its z-score, the difference of the means over the standard error of that difference
from both sides' σ and episode counts,

    z = (ours − theirs) / sqrt(σ_ours² / n_ours + σ_theirs² / n_theirs),

so |z| ≤ 2 is "within 2 SE": a difference that sampling alone explains about 95% of the
time. A cell whose two σ are both 0 has z = 0 when the means agree and ±∞ otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from atepomdp.experiment.sweep import team_episodes
from atepomdp.report.data import DISSERTATION_TABLES, load_dissertation_tables
from atepomdp.report.findings import FINDINGS, Case, Finding, verdict
from atepomdp.report.summaries import summarise_dissertation, summarise_results
from atepomdp.simulation import teams

#: the dissertation's episodes per configuration (§4.1.1)
DISSERTATION_EPISODES = 20
#: (metric, teammate) of a cell: the team's total time and collisions, the robot's thinking
CELL_METRICS: tuple[tuple[str, str], ...] = (
    ("total_time", ""),
    ("collisions", ""),
    ("thinking", "robot"),
)
#: how the fidelity tables and the heat map name a cell's metric
METRIC_LABELS = {"total_time": "total", "collisions": "collisions", "thinking": "thinking"}
#: a cell is within the dissertation's when |z| is at most this
WITHIN = 2.0
CELL_COLUMNS: tuple[str, ...] = (
    "table",
    "layout",
    "order",
    "team",
    "belief",
    "metric",
    "ours",
    "ours_sd",
    "ours_n",
    "theirs",
    "theirs_sd",
    "theirs_n",
    "z",
)


def z_score(
    ours: float, ours_sd: float, ours_n: int, theirs: float, theirs_sd: float, theirs_n: int
) -> float:
    """The difference of two means over its standard error from both sides' σ and n."""
    se = math.sqrt(ours_sd**2 / ours_n + theirs_sd**2 / theirs_n)
    difference = ours - theirs
    if se == 0.0:
        return 0.0 if abs(difference) < 1e-9 else math.copysign(math.inf, difference)
    return difference / se


Statistic = tuple[float, float, int]  # mean, population σ, episodes


def _our_statistics(results: pd.DataFrame) -> dict[tuple[str, ...], Statistic]:
    """(layout, order, team, belief, metric) -> (mean, population σ, episodes) of ours."""
    out: dict[tuple[str, ...], Statistic] = {}
    base = results
    if "collision_cost" in results.columns and results["collision_cost"].nunique() > 1:
        base = results[results["collision_cost"] == 1]
    episodes = team_episodes(base)
    keys = ["layout", "order", "team", "belief"]
    for key, group in episodes.groupby(keys, sort=False):
        for metric in ("total_time", "collisions"):
            values = group[metric]
            cell = (*tuple(key), metric)
            out[cell] = (
                float(values.mean()),
                float(values.std(ddof=0)),
                len(values),
            )
    robots = base[base["teammate"] == "robot"]
    for key, group in robots.groupby(keys, sort=False):
        values = group["thinking"]
        cell = (*tuple(key), "thinking")
        out[cell] = (
            float(values.mean()),
            float(values.std(ddof=0)),
            len(values),
        )
    return out


def fidelity_cells(
    results: pd.DataFrame, tables: pd.DataFrame, theirs_n: int = DISSERTATION_EPISODES
) -> pd.DataFrame:
    """Every cell of the dissertation's tables that ours has, with both sides and its z.

    Args:
        results: our per-episode rows (the main experiment, c = 1).
        tables: the transcribed tables (`atepomdp.report.data.load_dissertation_tables`).
        theirs_n: the dissertation's episodes per configuration.

    Returns:
        One row per cell (`CELL_COLUMNS`), in the dissertation's table and column order.
    """
    ours = _our_statistics(results)
    wanted = {(m, mate) for m, mate in CELL_METRICS}
    rows = []
    means = tables[tables["statistic"] == "mean"]
    sds = tables[tables["statistic"] == "sd"].set_index(
        ["layout", "order", "team", "belief", "teammate", "metric"]
    )["value"]
    for row in means.itertuples(index=False):
        if (row.metric, row.teammate) not in wanted or pd.isna(row.value):
            continue
        key = (row.layout, row.order, row.team, row.belief, row.metric)
        if key not in ours:
            continue
        mean, sd, n = ours[key]
        their_sd = float(sds.get((*key[:4], row.teammate, row.metric), np.nan))
        rows.append(
            dict(
                table=DISSERTATION_TABLES.get((row.layout, row.order), ""),
                layout=row.layout,
                order=row.order,
                team=row.team,
                belief=row.belief,
                metric=row.metric,
                ours=mean,
                ours_sd=sd,
                ours_n=n,
                theirs=float(row.value),
                theirs_sd=their_sd,
                theirs_n=theirs_n,
                z=z_score(mean, sd, n, float(row.value), their_sd, theirs_n),
            )
        )
    return pd.DataFrame(rows, columns=list(CELL_COLUMNS))


def cell_label(team: str, belief: str, metric: str) -> str:
    """A cell's column name in the fidelity tables: `D b_partial thinking`, `None total`."""
    return f"{teams.get(team).group_label(belief)} {METRIC_LABELS[metric]}"


def shares(cells: pd.DataFrame, by: str | None = None) -> pd.DataFrame:
    """How many cells are within 2 SE: overall (``by`` None), or per ``team`` / ``layout``
    / ``metric`` / ``order``; columns ``within``, ``cells``, ``share``."""
    inside = cells.assign(within=cells["z"].abs() <= WITHIN)
    if by is None:
        frame = pd.DataFrame(
            {"within": [int(inside["within"].sum())], "cells": [len(inside)]}, index=["all"]
        )
    else:
        if by == "team":
            inside = inside.assign(
                team=[
                    teams.get(t).group_label(b)
                    for t, b in zip(cells.team, cells.belief, strict=True)
                ]
            )
        grouped = inside.groupby(by, sort=False)["within"]
        frame = pd.DataFrame({"within": grouped.sum().astype(int), "cells": grouped.size()})
    frame["share"] = frame["within"] / frame["cells"].where(frame["cells"] > 0, 1)
    return frame


def z_text(z: float) -> str:
    """A z-score as the tables print it (two decimals, ±∞)."""
    if math.isinf(z):
        return "+∞" if z > 0 else "−∞"
    return f"{z:+.2f}"


#: a §4.3 finding with its cases on our numbers and on the dissertation's
FindingCases = tuple[Finding, list[Case], list[Case]]


def finding_cases(results: pd.DataFrame, tables: pd.DataFrame) -> list[FindingCases]:
    """Every §4.3 finding tested on our numbers and on the dissertation's, on the layouts
    and orders ours has: computed once for both the findings and the verdicts."""
    ours = summarise_results(results)
    pairs = set(zip(ours["layout"], ours["order"], strict=True))
    theirs = summarise_dissertation(tables)
    keep = [
        (lay, order) in pairs for lay, order in zip(theirs["layout"], theirs["order"], strict=True)
    ]
    theirs = theirs[keep]
    return [(finding, finding.test(ours), finding.test(theirs)) for finding in FINDINGS]


#: the `summarise_results` column that holds each cell metric
SUMMARY_COLUMNS = {"total_time": "total", "collisions": "collisions", "thinking": "robot_thinking"}


def verdicts_with_theirs_in(
    summary: pd.DataFrame, cells: pd.DataFrame, findings: Sequence[Finding] = FINDINGS
) -> list[str]:
    """Each finding's verdict on our numbers (``summary``, of `summarise_results`) with the
    given cells (rows of `fidelity_cells`) set to the dissertation's means: whether a
    verdict that differs differs because of those cells."""
    keys = zip(summary["layout"], summary["order"], summary["team"], summary["belief"], strict=True)
    row_of = {key: i for i, key in enumerate(keys)}
    columns = {
        name: summary[name].to_numpy(dtype=float, copy=True) for name in SUMMARY_COLUMNS.values()
    }
    for cell in cells.itertuples(index=False):
        at = row_of.get((cell.layout, cell.order, cell.team, cell.belief))
        if at is not None:
            columns[SUMMARY_COLUMNS[cell.metric]][at] = cell.theirs
    ours = summary.assign(**columns)
    return [verdict(finding.test(ours)) for finding in findings]


def verdicts(found: list[FindingCases]) -> list[tuple[str, str, str]]:
    """(claim, our verdict, the verdict on the dissertation's own numbers) of each finding."""
    return [(finding.claim, verdict(ours), verdict(theirs)) for finding, ours, theirs in found]


def verdict_pairs(results: pd.DataFrame, tables: pd.DataFrame) -> list[tuple[str, str, str]]:
    """(claim, our verdict, the verdict on the dissertation's own numbers) of every §4.3
    finding, tested on the layouts and orders ours has."""
    return verdicts(finding_cases(results, tables))


def fidelity_shares(results: pd.DataFrame) -> dict[str, int]:
    """The headline numbers: cells within 2 SE and §4.3 verdicts that match."""
    tables = load_dissertation_tables()
    cells = fidelity_cells(results, tables)
    verdicts = verdict_pairs(results, tables)
    return {
        "within": int((cells["z"].abs() <= WITHIN).sum()),
        "cells": len(cells),
        "verdicts": sum(a == b for _, a, b in verdicts),
        "findings": len(verdicts),
    }
