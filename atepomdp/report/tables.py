"""Tables laid out like the dissertation's 4.1–4.12: metrics × mean/σ, teams × teammate.

Means and standard deviations are over the episodes; σ is the population standard
deviation (ddof = 0), as the dissertation's tables use (e.g. tasks 2.5 ± 0.5 for an
even split of 2s and 3s). Total time and collisions belong to the team: they are
shown once, under the team's first teammate.
"""

from __future__ import annotations

import io

import pandas as pd

from atepomdp.experiment.sweep import team_episodes
from atepomdp.simulation import teams
from atepomdp.simulation.metrics import METRICS as EPISODE_METRICS

#: (column, row label) of the dissertation's tables, from the simulation's metrics
TABLE_METRICS: tuple[tuple[str, str], ...] = tuple(
    (column, label)
    for label, column, _ in EPISODE_METRICS
    if column in ("tasks", "thinking", "acting", "total_time", "collisions")
)
#: the metrics of the whole team, shown once under its first teammate
TEAM_METRICS = frozenset(column for _, column, per_mate in EPISODE_METRICS if not per_mate)
STATISTICS: tuple[tuple[str, str], ...] = (("mean", "mean"), ("sd", "σ"))


def group_label(team: str, belief: str) -> str:
    """A column group's heading: `ATE-POMDP (D) b_partial`, `Random`."""
    return teams.get(team).group_label(belief)


def teammate_label(name: str) -> str:
    """A teammate's heading as in the dissertation: `Human`, `Robot`."""
    return name[:1].upper() + name[1:]


def _stat(values: pd.Series, statistic: str) -> float:
    """Mean or population σ of one metric over the episodes."""
    return float(values.mean()) if statistic == "mean" else float(values.std(ddof=0))


def results_table(results: pd.DataFrame, layout: str, order: str) -> pd.DataFrame:
    """One layout and order as a table: index (metric, statistic), columns (team, teammate).

    `results` holds the main experiment's episodes (one collision cost). Cells without a
    value (team metrics under the second teammate, collisions of None and Human) are NaN.
    """
    part = results[(results["layout"] == layout) & (results["order"] == order)]
    # each team's rows and team episodes, split once (first-seen order, rows in order)
    runs_of = dict(iter(part.groupby(["team", "belief"], sort=False)))
    episodes_of = dict(iter(team_episodes(part).groupby(["team", "belief"], sort=False)))
    columns: list[tuple[str, str]] = []
    cells: dict[tuple[str, str], list[float]] = {}
    for team, belief in teams.groups(order):
        if (team, belief) not in runs_of:
            continue
        runs, episodes = runs_of[(team, belief)], episodes_of[(team, belief)]
        for i, (mate, rows) in enumerate(runs.groupby("teammate", sort=False)):
            column = (group_label(team, belief), teammate_label(str(mate)))
            columns.append(column)
            values = []
            for metric, _ in TABLE_METRICS:
                for statistic, _ in STATISTICS:
                    if metric in TEAM_METRICS:
                        # N/A in the dissertation's tables: a team without a robot
                        no_robot = not teams.get(team).has_robot
                        if i > 0 or (metric == "collisions" and no_robot):
                            values.append(float("nan"))
                        else:
                            values.append(_stat(episodes[metric], statistic))
                    else:
                        values.append(_stat(rows[metric], statistic))
            cells[column] = values
    index = pd.MultiIndex.from_tuples(
        [(label, stat) for _, label in TABLE_METRICS for _, stat in STATISTICS],
        names=["metric", "statistic"],
    )
    table = pd.DataFrame(cells, index=index)
    table.columns = pd.MultiIndex.from_tuples(columns, names=["team", "teammate"])
    return table


def to_csv(table: pd.DataFrame) -> str:
    """The table as CSV: two header rows (team, teammate), 4 decimals, empty where no value."""
    buffer = io.StringIO()
    table.round(4).to_csv(buffer, float_format="%.4f", lineterminator="\n")
    return buffer.getvalue()


def _cell(value: float) -> str:
    """A number as the report prints it (2 decimals), or N/A."""
    return "N/A" if pd.isna(value) else f"{value:.2f}"


def to_markdown(table: pd.DataFrame, title: str) -> str:
    """The table as a GitHub Markdown table under a title line."""
    head = ["Metric", ""] + [f"{team}<br>{mate}" for team, mate in table.columns]
    lines = [f"**{title}**", "", "| " + " | ".join(head) + " |"]
    lines.append("|" + "---|" * 2 + "---:|" * len(table.columns))
    for (metric, stat), row in zip(table.index, table.to_numpy(), strict=True):
        cells = [
            _blank_team_cell(table, col, metric, v)
            for col, v in zip(table.columns, row, strict=True)
        ]
        label = metric if stat == "mean" else ""
        lines.append("| " + " | ".join([label, stat, *cells]) + " |")
    return "\n".join(lines) + "\n"


def _blank_team_cell(
    table: pd.DataFrame, column: tuple[str, str], metric: str, value: float
) -> str:
    """A team metric under its second teammate is blank, not N/A; other gaps are N/A."""
    team, mate = column
    first = next(m for t, m in table.columns if t == team)
    if metric in {"Total Time", "Collisions"} and mate != first:
        return ""
    return _cell(value)


def _tex(text: str) -> str:
    """Escape the few LaTeX specials that appear in headings."""
    return text.replace("_", r"\_").replace("&", r"\&").replace("%", r"\%")


def to_latex(table: pd.DataFrame, caption: str, label: str) -> str:
    """The table as a LaTeX `table` with team headings spanning their teammates."""
    groups = list(dict.fromkeys(team for team, _ in table.columns))
    spans = {g: sum(1 for t, _ in table.columns if t == g) for g in groups}
    out = [
        r"\begin{table}[ht]",
        r"\centering\small",
        r"\begin{tabular}{ll" + "r" * len(table.columns) + "}",
        r"\hline",
        "Metric & & "
        + " & ".join(rf"\multicolumn{{{spans[g]}}}{{c}}{{{_tex(g)}}}" for g in groups)
        + r" \\",
        " & & " + " & ".join(_tex(mate) for _, mate in table.columns) + r" \\",
        r"\hline",
    ]
    for (metric, stat), row in zip(table.index, table.to_numpy(), strict=True):
        label = metric if stat == "mean" else ""
        symbol = r"$\bar{x}$" if stat == "mean" else r"$\sigma$"
        cells = []
        for group in groups:
            values = [v for (t, _), v in zip(table.columns, row, strict=True) if t == group]
            if metric in {"Total Time", "Collisions"}:
                cells.append(rf"\multicolumn{{{spans[group]}}}{{c}}{{{_cell(values[0])}}}")
            else:
                cells.extend(_cell(v) for v in values)
        out.append(f"{label} & {symbol} & " + " & ".join(cells) + r" \\")
    out += [r"\hline", r"\end{tabular}", rf"\caption{{{_tex(caption)}}}", rf"\label{{{label}}}"]
    out.append(r"\end{table}")
    return "\n".join(out) + "\n"


def side_by_side_markdown(ours: pd.DataFrame, theirs: pd.DataFrame, title: str) -> str:
    """A Markdown table of our numbers with the dissertation's in parentheses: `ours (theirs)`."""
    columns = [c for c in ours.columns if c in theirs.columns]
    head = ["Metric", ""] + [f"{team}<br>{mate}" for team, mate in columns]
    lines = [
        f"**{title}** — ours (dissertation)",
        "",
        "| " + " | ".join(head) + " |",
        "|---|---|" + "---:|" * len(columns),
    ]
    mine, other = ours[columns].to_numpy(), theirs.loc[ours.index, columns].to_numpy()
    for (metric, stat), ours_row, theirs_row in zip(ours.index, mine, other, strict=True):
        cells = []
        for column, a, b in zip(columns, ours_row, theirs_row, strict=True):
            if pd.isna(a) and pd.isna(b):
                first = next(m for t, m in columns if t == column[0])
                cells.append("" if column[1] != first else "N/A")
            else:
                cells.append(f"{_cell(a)} ({_cell(b)})")
        lines.append("| " + " | ".join([metric if stat == "mean" else "", stat, *cells]) + " |")
    return "\n".join(lines) + "\n"
