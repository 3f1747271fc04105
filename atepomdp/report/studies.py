"""The studies at scale in the results folder: tables, figures and report.md.

Generalisation (chapter 4's teams on random layouts): per order, each team's mean total
time, collisions, total time against the person alone (None) and rank among the teams
on a layout, averaged over the layouts with 95% intervals (layouts are the unit:
mean ± 1.96 standard errors); and each §4.3 finding tested on every random layout the
same way as on the dissertation's own numbers (`atepomdp.report.findings`), with the
share of layouts it holds on and its Wilson interval. Scaling: the models' sizes, seeds,
solve costs and memory per size, and where each set of models stops fitting.
Robustness: the D robot's indication accuracy, collisions, resets and thinking against
pauses, detours and sensor noise, single-trajectory against robust models. People: the
teams of several people, total time, collisions and tasks per person.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from atepomdp import _io
from atepomdp.experiment.studies.generalisation import GeneralisationStudy
from atepomdp.experiment.studies.people import PeopleStudy, RobustnessStudy
from atepomdp.experiment.studies.scaling import ScalingStudy
from atepomdp.experiment.studies.store import read_results
from atepomdp.intervals import mean_interval, wilson_interval
from atepomdp.pomdp.pictures import save_figure
from atepomdp.report.data import load_dissertation_tables
from atepomdp.report.findings import FINDINGS, Case, verdict
from atepomdp.report.summaries import SUMMARY_KEYS, summarise_dissertation, summarise_results
from atepomdp.simulation import teams
from atepomdp.simulation.world import ORDERS

RANK_COLUMNS: tuple[str, ...] = (
    "order",
    "team",
    "belief",
    "label",
    "layouts",
    "total",
    "total_low",
    "total_high",
    "vs_none",
    "vs_none_low",
    "vs_none_high",
    "collisions",
    "collisions_low",
    "collisions_high",
    "rank",
    "rank_low",
    "rank_high",
    "best_robot",
)


def team_rankings(summary: pd.DataFrame) -> pd.DataFrame:
    """Per order and team, over the layouts: total time, total time / None's, collisions,
    rank among the teams on the layout (1 = fastest; ties share the mean rank), and the
    share of layouts where it is the (or a) fastest robot team; with 95% intervals."""
    frame = summary.copy()
    frame["rank"] = frame.groupby(["layout", "order"])["total"].rank(method="average")
    none = frame[frame["team"] == "none"].set_index(["layout", "order"])["total"]
    frame["vs_none"] = frame["total"] / frame.set_index(["layout", "order"]).index.map(none)
    robots = frame[frame["team"].map(lambda t: teams.get(t).has_robot)]
    fastest = robots.groupby(["layout", "order"])["total"].transform("min")
    frame["best_robot"] = np.nan
    frame.loc[robots.index, "best_robot"] = (robots["total"] <= fastest + 1e-9).astype(float)
    rows = []
    for order in [o for o in ORDERS if o in set(frame["order"])]:
        for team, belief in teams.groups(order, set(frame["team"])):
            part = frame[
                (frame["order"] == order) & (frame["team"] == team) & (frame["belief"] == belief)
            ]
            if part.empty:
                continue
            total, vs_none = mean_interval(part["total"]), mean_interval(part["vs_none"])
            collisions, rank = mean_interval(part["collisions"]), mean_interval(part["rank"])
            best = part["best_robot"].dropna()
            rows.append(
                (
                    order,
                    team,
                    belief,
                    teams.get(team).group_label(belief),
                    len(part),
                    *total,
                    *vs_none,
                    *collisions,
                    *rank,
                    float(best.mean()) if len(best) else math.nan,
                )
            )
    return pd.DataFrame(rows, columns=list(RANK_COLUMNS))


def findings_over_layouts(summary: pd.DataFrame) -> pd.DataFrame:
    """Each §4.3 finding on the random layouts (cases held, of how many, Wilson interval)
    and its verdict on the dissertation's own numbers, tested the same way."""
    theirs = summarise_dissertation(load_dissertation_tables())
    by_layout = [group for _, group in summary.groupby("layout", sort=False)]
    rows = []
    for finding in FINDINGS:
        cases: list[Case] = []
        for group in by_layout:  # each case is one layout's: test them a layout at a time
            cases += finding.test(group.reset_index(drop=True))
        held = sum(c.holds for c in cases)
        low, high = wilson_interval(held, len(cases))
        rows.append(
            {
                "finding": finding.key,
                "claim": finding.claim,
                "dissertation": verdict(finding.test(theirs)),
                "cases": len(cases),
                "held": held,
                "share": held / len(cases) if cases else math.nan,
                "share_low": low,
                "share_high": high,
                "verdict": verdict(cases),
            }
        )
    return pd.DataFrame(rows)


def random_collisions_by_size(summary: pd.DataFrame, layouts: pd.DataFrame) -> pd.DataFrame:
    """Random's mean collisions per episode by grid cells and by objects (the random-layout
    form of 'Random's collisions grow as the grids grow': the dissertation's larger grids
    also had more objects), with 95% intervals over layouts."""
    rnd = summary[summary["team"] == "random"].merge(layouts, on="layout")
    rnd["cells"] = rnd["rows"] * rnd["cols"]
    rows = []
    for by in ("cells", "objects"):
        for (order, value), part in rnd.groupby(["order", by], sort=True):
            mean, low, high = mean_interval(part["collisions"])
            rows.append(
                {"order": order, "by": by, "value": value, "layouts": len(part), "mean": mean}
                | {"low": low, "high": high}
            )
    return pd.DataFrame(rows, columns=["order", "by", "value", "layouts", "mean", "low", "high"])


def _grows(part: pd.DataFrame) -> str:
    """Whether the largest value's interval lies above the smallest's."""
    part = part.sort_values("value")
    first, last = part.iloc[0], part.iloc[-1]
    if last["low"] > first["high"]:
        return (
            f"grows ({first['mean']:.2f} at {first['value']} to {last['mean']:.2f} "
            f"at {last['value']})"
        )
    return (
        f"does not grow beyond its intervals ({first['mean']:.2f} at {first['value']}, "
        f"{last['mean']:.2f} at {last['value']})"
    )


def ranking_figure(rankings: pd.DataFrame, path: Path) -> Path:
    """Per order, each team's mean rank and total time against None's, with 95% intervals."""
    orders = [o for o in ORDERS if o in set(rankings["order"])]
    fig, axes = plt.subplots(2, len(orders), figsize=(6.2 * len(orders), 7.4), squeeze=False)
    for column, order in enumerate(orders):
        part = rankings[rankings["order"] == order].iloc[::-1]
        ys = np.arange(len(part))
        colours = [
            teams.get(t).colours[b] for t, b in zip(part["team"], part["belief"], strict=True)
        ]
        for row, (metric, label) in enumerate(
            (("rank", "mean rank on a layout (1 = fastest)"), ("vs_none", "total time / None's"))
        ):
            ax = axes[row][column]
            mean = part[metric].to_numpy()
            low, high = part[f"{metric}_low"], part[f"{metric}_high"]
            err = np.vstack([mean - low, high - mean]).clip(min=0)
            ax.barh(ys, mean, xerr=err, color=colours, edgecolor="black", linewidth=0.5, capsize=3)
            ax.set_yticks(ys, [lbl.replace(" b_", "\nb_") for lbl in part["label"]], fontsize=8)
            ax.set_xlabel(label)
            ax.grid(axis="x", alpha=0.3)
            if row == 0:
                ax.set_title(f"{order} order ({int(part['layouts'].max())} layouts)")
            if metric == "vs_none":
                ax.axvline(1.0, color="black", linewidth=0.8)
                ax.set_xlim(left=max(0.0, float(part["vs_none_low"].min()) - 0.1))
    fig.suptitle("Chapter 4's teams on random layouts: means over layouts, 95% intervals")
    fig.tight_layout()
    return _save(fig, path)


def findings_figure(findings: pd.DataFrame, path: Path) -> Path:
    """The share of random layouts each finding holds on, with its Wilson interval."""
    part = findings[findings["cases"] > 0].iloc[::-1]
    fig, ax = plt.subplots(figsize=(8.5, 0.45 * len(part) + 1.6))
    ys = np.arange(len(part))
    share = part["share"].to_numpy()
    # clipped: at a share of 1 the interval's top is 1 only up to rounding
    err = np.vstack([share - part["share_low"], part["share_high"] - share]).clip(min=0)
    ax.barh(ys, share, xerr=err, color="#1f77b4", edgecolor="black", linewidth=0.5, capsize=3)
    ax.set_yticks(ys, list(part["finding"]), fontsize=9)
    ax.set_xlim(0, 1)
    ax.set_xlabel("share of random-layout cases where the finding holds (95% Wilson interval)")
    ax.grid(axis="x", alpha=0.3)
    fig.suptitle("The dissertation's §4.3 findings beyond its six layouts")
    fig.tight_layout()
    return _save(fig, path)


#: marker and colour per (model set, method) in the scaling figure
_STYLE = {
    ("per-perspective", "grid"): ("o", "#1f77b4"),
    ("per-perspective", "incprune"): ("s", "#2ca02c"),
    ("full", "grid"): ("D", "#d62728"),
    ("full", "incprune"): ("^", "#9467bd"),
}


def scaling_figure(results: pd.DataFrame, study: ScalingStudy, path: Path) -> Path:
    """Log-log: cost (seconds) and peak memory against the largest model's states; filled
    markers solved, hollow ones stopped (drawn where they were stopped)."""
    tried = results[(results["outcome"] != "not tried") & (results["states_max"] > 0)]
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.2))
    for (models, method), part in tried.groupby(["models", "method"], sort=False):
        marker, colour = _STYLE.get((models, method), ("x", "black"))
        label = f"{models}, {method}"
        for ax, column in zip(axes, ("seconds", "peak_mb"), strict=True):
            solved = part[part["outcome"] == "solved"]
            stopped = part[part["outcome"] != "solved"]
            ax.loglog(solved["states_max"], solved[column], marker, color=colour, label=label, ms=6)
            if not stopped.empty:
                ax.loglog(
                    stopped["states_max"],
                    stopped[column],
                    marker,
                    color=colour,
                    markerfacecolor="none",
                    ms=8,
                    label=f"{label} (stopped)",
                )
    axes[0].axhline(study.time_limit, color="black", linestyle="--", linewidth=1)
    axes[0].axhline(study.hard_limit, color="grey", linestyle=":", linewidth=1)
    axes[0].set_ylabel("seconds: build + seed beliefs + solve (the set)")
    axes[1].axhline(study.memory_mb, color="black", linestyle="--", linewidth=1)
    axes[1].set_ylabel("peak memory of measurer and solver (MB)")
    for ax in axes:
        ax.set_xlabel("states of the largest model of the set")
        ax.grid(which="both", alpha=0.25)
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(
        f"ATE-POMDP (D) models of random square layouts: dashed {study.time_limit:g} s and "
        f"{study.memory_mb / 1024:g} GB, dotted the {study.hard_limit:g} s stop"
    )
    fig.tight_layout()
    return _save(fig, path)


def scaling_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per size, model set and method: medians over the replicates, and how many fit."""
    rows = []
    for (side, objects, models, method), part in results.groupby(
        ["side", "objects", "models", "method"], sort=True
    ):
        reached = part[part["states"] > 0]
        solved = part[part["outcome"] == "solved"]
        outcomes = ", ".join(f"{k} {v}" for k, v in part["outcome"].value_counts().items())
        rows.append(
            {
                "size": f"{side}x{side}",
                "objects": objects,
                "models": models,
                "method": method,
                "n_models": _median_int(reached["n_models"]),
                "states_max": _median_int(reached["states_max"]),
                "states": _median_int(reached["states"]),
                "seeds": _median_int(solved["seeds"]) if method == "grid" else "",
                "seconds": _median(solved["seconds"]),
                "vectors": _median_int(solved["vectors"]),
                "peak_mb": _median(part["peak_mb"]),
                "fits": f"{int(part['fits'].sum())}/{len(part)}",
                "outcomes": outcomes,
            }
        )
    order = {"per-perspective": 0, "full": 1}
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["_m"] = table["models"].map(order)
    return table.sort_values(["_m", "method", "objects"], kind="stable").drop(columns="_m")


def _median(values: pd.Series) -> float:
    """The median of the finite values, NaN when none."""
    x = values.astype(float).dropna()
    return float(x.median()) if len(x) else math.nan


def _median_int(values: pd.Series) -> str:
    """The median as a whole number ('' when none)."""
    m = _median(values)
    return "" if math.isnan(m) else str(round(m))


def breaking_points(results: pd.DataFrame) -> dict[tuple[str, str], str]:
    """Per model set and method: the first size on which no replicate fits, or that every
    size measured fits."""
    out = {}
    for (models, method), part in results.groupby(["models", "method"], sort=False):
        sizes = sorted(set(zip(part["side"], part["objects"], strict=True)))
        failing = [s for s in sizes if not part[part["side"] == s[0]]["fits"].any()]
        if failing:
            side, objects = failing[0]
            fitting = [s for s in sizes if s < failing[0]]
            last = f"; the largest that fits: {fitting[-1][0]}x{fitting[-1][0]}/{fitting[-1][1]}"
            out[(models, method)] = f"stops fitting at {side}x{side}/{objects} objects" + (
                last if fitting else ""
            )
        else:
            side, objects = sizes[-1]
            out[(models, method)] = f"fits on every size up to {side}x{side}/{objects} objects"
    return out


def _save(fig: Figure, path: Path) -> Path:
    """Write a figure atomically (its folder created), then close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        return save_figure(fig, path)
    finally:
        plt.close(fig)


def markdown_table(frame: pd.DataFrame, digits: int = 2) -> list[str]:
    """A frame as Markdown table lines (numbers to ``digits`` decimals, NaN blank)."""

    def cell(value: object) -> str:
        """One cell."""
        if isinstance(value, float | np.floating):
            return "" if math.isnan(value) else f"{value:.{digits}f}"
        return str(value)

    lines = ["| " + " | ".join(map(str, frame.columns)) + " |"]
    lines.append("|" + "---|" * len(frame.columns))
    lines += [
        "| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)
    ]
    return lines


def _interval(mean: float, low: float, high: float, digits: int = 2) -> str:
    """`12.34 [12.01, 12.67]`."""
    if math.isnan(mean):
        return ""
    if math.isnan(low):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def generalisation_section(out: Path, results: pd.DataFrame) -> list[str]:
    """The generalisation study's section: rankings, findings, Random by size; writes its
    tables and figures under OUT."""
    summary = summarise_results(results)
    layouts = results.drop_duplicates("layout")[["layout", "rows", "cols", "objects"]]
    rankings = team_rankings(summary)
    findings = findings_over_layouts(summary)
    by_size = random_collisions_by_size(summary, layouts)
    (out / "tables").mkdir(parents=True, exist_ok=True)
    _io.write_csv(out / "tables" / "generalisation-summary.csv", summary)
    _io.write_csv(out / "tables" / "generalisation-rankings.csv", rankings)
    _io.write_csv(out / "tables" / "generalisation-findings.csv", findings)
    _io.write_csv(out / "tables" / "generalisation-random-collisions.csv", by_size)
    ranks_png = ranking_figure(rankings, out / "figures" / "generalisation-rankings.png")
    findings_png = findings_figure(findings, out / "figures" / "generalisation-findings.png")
    n_layouts = results["layout"].nunique()
    episodes = int(results.groupby([*SUMMARY_KEYS])["episode"].nunique().max())
    sizes = f"{layouts['rows'].min()}..{layouts['rows'].max()} x {layouts['cols'].min()}.."
    sizes += f"{layouts['cols'].max()}, {layouts['objects'].min()}..{layouts['objects'].max()}"
    lines = [
        "## Chapter 4's teams on random layouts",
        "",
        f"{n_layouts} random layouts ({sizes} objects, one start), {episodes} episodes per "
        "team and order, collision cost 1; every team on a layout meets the same start cells "
        "and orders. Means over the layouts with 95% intervals (layouts are the unit). "
        "Rank: 1 = the fastest team on that layout (ties share). Best robot: the share of "
        "layouts where it is a fastest robot team. Rows: `generalisation.parquet`.",
        "",
    ]
    for order in [o for o in ORDERS if o in set(rankings["order"])]:
        part = rankings[rankings["order"] == order]
        shown = pd.DataFrame(
            {
                "team": part["label"],
                "total time": [
                    _interval(*r) for r in part[["total", "total_low", "total_high"]].to_numpy()
                ],
                "/ None": [
                    _interval(r[0], r[1], r[2], digits=3)
                    for r in part[["vs_none", "vs_none_low", "vs_none_high"]].to_numpy()
                ],
                "collisions": [
                    _interval(*r)
                    for r in part[["collisions", "collisions_low", "collisions_high"]].to_numpy()
                ],
                "rank": [_interval(*r) for r in part[["rank", "rank_low", "rank_high"]].to_numpy()],
                "best robot": [
                    "" if math.isnan(v) else f"{100 * v:.0f}%" for v in part["best_robot"]
                ],
            }
        )
        lines += [f"**{order} order**", "", *markdown_table(shown), ""]
    robots = rankings[rankings["team"].map(lambda t: teams.get(t).has_robot)]
    sentences = []
    for order in [o for o in ORDERS if o in set(robots["order"])]:
        part = robots[robots["order"] == order].sort_values("rank")
        first, second = part.iloc[0], part.iloc[1] if len(part) > 1 else part.iloc[0]
        apart = first["rank_high"] < second["rank_low"]
        sentences.append(
            f"in {order} order {first['label']} ranks best of the robot teams (mean rank "
            f"{first['rank']:.2f}, next {second['label']} {second['rank']:.2f}; the intervals "
            + ("do not overlap)" if apart else "overlap)")
        )
    lines += [
        f"![team rankings]({ranks_png.relative_to(out)})",
        "",
        "What it shows: " + "; ".join(sentences) + ".",
        "",
        "### The §4.3 findings beyond the six layouts",
        "",
        "Each finding is tested on every random layout (and order) exactly as on the "
        "dissertation's numbers. Layout-specific findings (Sample's, the 6x6/7x7 "
        "comparison) have no random-layout case; Random's growth with the grid is shown "
        "by size below instead.",
        "",
    ]
    shown = findings.assign(
        **{
            "random layouts": [
                f"{r.verdict}"
                if not r.cases
                else f"{r.held}/{r.cases} = {100 * r.share:.1f}% "
                f"[{100 * r.share_low:.1f}, {100 * r.share_high:.1f}]"
                for r in findings.itertuples()
            ],
            "dissertation's six": findings["dissertation"],
        }
    )[["claim", "dissertation's six", "random layouts"]]
    lines += [*markdown_table(shown), "", f"![findings]({findings_png.relative_to(out)})", ""]
    tested = findings[findings["cases"] > 0]
    holds = tested[tested["share_low"] >= 0.95]["finding"].tolist()
    fails = tested[tested["share_high"] < 0.5]["finding"].tolist()
    lines += [
        f"What it shows: of the {len(tested)} findings with random-layout cases, "
        f"{len(holds)} hold on at least 95% of them ({', '.join(holds) or 'none'}), "
        f"{len(fails)} on fewer than half ({', '.join(fails) or 'none'}) and "
        f"{len(tested) - len(holds) - len(fails)} in between (by the 95% interval)"
        + (
            ": beyond its six layouts most of the dissertation's findings are tendencies "
            "that hold on most layouts, not rules that hold on every one."
            if len(tested) - len(holds) - len(fails) > len(tested) / 2
            else "."
        ),
        "",
        "**Random's collisions by grid cells and by objects** (mean per episode, 95% interval):",
        "",
    ]
    table = by_size.assign(
        collisions=[_interval(*r) for r in by_size[["mean", "low", "high"]].to_numpy()]
    )[["order", "by", "value", "layouts", "collisions"]]
    lines += [*markdown_table(table), ""]
    for (order, by), part in by_size.groupby(["order", "by"], sort=False):
        lines.append(f"- {order} order: by {by}, Random's collisions {_grows(part)}.")
    return [*lines, ""]


def scaling_section(out: Path, results: pd.DataFrame, study: ScalingStudy) -> list[str]:
    """The scaling study's section: the table per size, the log-log figure, where each set
    stops fitting."""
    table = scaling_table(results)
    (out / "tables").mkdir(parents=True, exist_ok=True)
    _io.write_csv(out / "tables" / "scaling.csv", table)
    figure = scaling_figure(results, study, out / "figures" / "scaling.png")
    points = breaking_points(results)
    lines = [
        "## Larger worlds: the full model against the per-perspective ones",
        "",
        f"Random square layouts, one start, {study.replicates} per size; the D models. A set "
        "of models *fits* when it is built, its grid seeds made and solved within "
        f"{study.time_limit:g} s and under {study.memory_mb / 1024:g} GB (measured: the peak "
        "resident memory of the measuring process and its solver). A measurement is stopped "
        f"after {study.hard_limit:g} s or at the memory limit; once a set and method was "
        "stopped on every layout of a size, larger sizes are not tried. States: the largest "
        "model of the set (and the set's sum); seeds: the grid's seed beliefs (every belief "
        "a robot can start from); medians over the replicates. Rows: `scaling.parquet`. "
        "Times are this machine's, under its load at the time.",
        "",
        *markdown_table(table, digits=2),
        "",
        f"![scaling]({figure.relative_to(out)})",
        "",
        "What it shows: "
        + "; ".join(f"{models} by {method} {text}" for (models, method), text in points.items())
        + ".",
        "",
    ]
    return lines


def _episodes_of(results: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """One row per episode of each configuration (the episode-level metrics)."""
    return results.drop_duplicates([*keys, "episode"])


def robustness_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per factor, value and model set: the share of indications that named the person's
    true task (Wilson interval over the indications), and the mean collisions, resets,
    thinking and total time per episode (95% intervals over the episodes)."""
    rows = []
    for (factor, value, models), part in results.groupby(["factor", "value", "models"], sort=True):
        indications, correct = int(part["indications"].sum()), int(part["correct"].sum())
        low, high = wilson_interval(correct, indications)
        row: dict[str, Any] = {
            "factor": factor,
            "value": value,
            "models": models,
            "episodes": len(part),
            "indications": indications,
            "accuracy": correct / indications if indications else math.nan,
            "accuracy_low": low,
            "accuracy_high": high,
        }
        for metric in ("collisions", "resets", "thinking", "total_time", "uncertain"):
            mean, lo, hi = mean_interval(part[metric])
            row.update({metric: mean, f"{metric}_low": lo, f"{metric}_high": hi})
        rows.append(row)
    return pd.DataFrame(rows)


_MODEL_STYLE = {"single": ("o-", "#1f77b4"), "robust": ("s--", "#d62728")}


def robustness_figure(table: pd.DataFrame, path: Path) -> Path:
    """Accuracy, collisions, resets and thinking time against each factor's value, one
    line per model set, with 95% intervals."""
    factors = list(dict.fromkeys(table["factor"]))
    metrics = (
        ("accuracy", "indications right"),
        ("collisions", "collisions / episode"),
        ("resets", "resets / episode"),
        ("thinking", "robot thinking steps"),
    )
    fig, axes = plt.subplots(
        len(metrics), len(factors), figsize=(4.2 * len(factors), 2.6 * len(metrics)), squeeze=False
    )
    for column, factor in enumerate(factors):
        for row, (metric, label) in enumerate(metrics):
            ax = axes[row][column]
            for models, part in table[table["factor"] == factor].groupby("models", sort=False):
                style, colour = _MODEL_STYLE.get(str(models), ("x-", "black"))
                part = part.sort_values("value")
                mean = part[metric].to_numpy(dtype=float)
                low = part[f"{metric}_low"].to_numpy(dtype=float)
                high = part[f"{metric}_high"].to_numpy(dtype=float)
                err = np.nan_to_num(np.vstack([mean - low, high - mean])).clip(min=0)
                ax.errorbar(part["value"], mean, yerr=err, fmt=style, color=colour, capsize=3)
                ax.plot([], [], style, color=colour, label=f"{models} models")
            ax.set_xlabel(factor)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(factor)
                ax.legend(fontsize=7)
    fig.suptitle("ATE-POMDP (D) with realistic people: means and 95% intervals")
    fig.tight_layout()
    return _save(fig, path)


def robustness_section(out: Path, results: pd.DataFrame) -> list[str]:
    """The robustness study's section: its table, figure and what it shows."""
    table = robustness_table(results)
    (out / "tables").mkdir(parents=True, exist_ok=True)
    _io.write_csv(out / "tables" / "robustness.csv", table)
    figure = robustness_figure(table, out / "figures" / "robustness.png")
    shown = pd.DataFrame(
        {
            "factor": table["factor"],
            "value": table["value"].map(lambda v: f"{v:g}"),
            "models": table["models"],
            "indications right": [
                _interval(*r)
                for r in table[["accuracy", "accuracy_low", "accuracy_high"]].to_numpy()
            ],
            **{
                name: [
                    _interval(*r)
                    for r in table[[metric, f"{metric}_low", f"{metric}_high"]].to_numpy()
                ]
                for name, metric in (
                    ("collisions", "collisions"),
                    ("resets", "resets"),
                    ("thinking", "thinking"),
                    ("total time", "total_time"),
                )
            },
        }
    )
    layouts_ = ", ".join(sorted(set(results["layout"])))
    episodes = int(results.groupby(["task", "models"])["episode"].nunique().max())
    sentences = []
    for factor in dict.fromkeys(table["factor"]):
        part = table[table["factor"] == factor]
        top = part["value"].max()
        at = part[part["value"] == top].set_index("models")
        if not {"single", "robust"} <= set(at.index):
            continue
        single, robust = at.loc["single"], at.loc["robust"]
        sentences.append(
            f"at {factor} {top:g} the single-trajectory robot resets "
            f"{_interval(single['resets'], single['resets_low'], single['resets_high'])} times "
            "an episode and the robust one "
            f"{_interval(robust['resets'], robust['resets_low'], robust['resets_high'])}, "
            f"with {100 * single['accuracy']:.0f}% and {100 * robust['accuracy']:.0f}% of "
            "their indications right"
        )
    return [
        "## Realistic people: the single-trajectory model against the robust one",
        "",
        f"The ATE-POMDP (D) robot (b_partial, random order) on {layouts_}, {episodes} episodes "
        "per value and model set, the same episodes for both: the person pauses (p, the "
        "robust models' dwell states), detours (ε) or is seen through a noisy sensor (q); "
        "the robust models see a detour as a wrong move (noise 1 - (1 - q)(1 - ε)). "
        "Indications right: the share naming the person's true task (Wilson 95% interval "
        "over the indications); the rest are means per episode with 95% intervals. "
        "Rows: `robustness.parquet`.",
        "",
        *markdown_table(shown),
        "",
        f"![robustness]({figure.relative_to(out)})",
        "",
        "What it shows: " + ("; ".join(sentences) or "no factor has both model sets") + ".",
        "",
    ]


def people_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per layout, number of people and team: total time, collisions and resets per
    episode, each person's and the robot's tasks (95% intervals over the episodes)."""
    rows = []
    for (layout, people, team), part in results.groupby(["layout", "people", "team"], sort=False):
        episodes = _episodes_of(part, ["layout", "people", "team"])
        row: dict[str, Any] = {
            "layout": layout,
            "people": int(people),
            "team": team,
            "label": teams.get(str(team)).label,
            "episodes": len(episodes),
        }
        for metric in ("total_time", "collisions", "resets"):
            mean, lo, hi = mean_interval(episodes[metric])
            row.update({metric: mean, f"{metric}_low": lo, f"{metric}_high": hi})
        persons = part[part["role"] == "person"]
        row["person_tasks"] = " / ".join(
            f"{persons[persons['teammate'] == who]['tasks'].mean():.2f}"
            for who in dict.fromkeys(persons["teammate"])
        )
        robot = part[part["role"] != "person"]
        row["robot_tasks"] = float(robot["tasks"].mean()) if len(robot) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def people_figure(table: pd.DataFrame, path: Path) -> Path:
    """Per layout, each team's total time with 1, 2, ... people (95% intervals)."""
    layouts_ = list(dict.fromkeys(table["layout"]))
    fig, axes = plt.subplots(1, len(layouts_), figsize=(6 * len(layouts_), 4.2), squeeze=False)
    counts = sorted(set(table["people"]))
    width = 0.8 / max(len(counts), 1)
    for ax, layout in zip(axes[0], layouts_, strict=True):
        part = table[table["layout"] == layout]
        labels = list(dict.fromkeys(part["label"]))
        xs = np.arange(len(labels))
        for i, n in enumerate(counts):
            bars = part[part["people"] == n].set_index("label").reindex(labels)
            mean = bars["total_time"].to_numpy(dtype=float)
            err = np.nan_to_num(
                np.vstack([mean - bars["total_time_low"], bars["total_time_high"] - mean])
            ).clip(min=0)
            ax.bar(xs + i * width, mean, width, yerr=err, capsize=3, label=f"{n} people")
        ax.set_xticks(xs + width * (len(counts) - 1) / 2, labels, fontsize=8)
        ax.set_ylabel("total time (steps)")
        ax.set_title(layout)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Teams of several people: total time, means and 95% intervals")
    fig.tight_layout()
    return _save(fig, path)


def people_section(out: Path, results: pd.DataFrame) -> list[str]:
    """The study of several people's section: its table, figure and what it shows."""
    table = people_table(results)
    (out / "tables").mkdir(parents=True, exist_ok=True)
    _io.write_csv(out / "tables" / "people.csv", table)
    figure = people_figure(table, out / "figures" / "people.png")
    shown = pd.DataFrame(
        {
            "layout": table["layout"],
            "people": table["people"],
            "team": table["label"],
            **{
                name: [
                    _interval(*r)
                    for r in table[[metric, f"{metric}_low", f"{metric}_high"]].to_numpy()
                ]
                for name, metric in (
                    ("total time", "total_time"),
                    ("collisions", "collisions"),
                    ("resets", "resets"),
                )
            },
            "tasks per person": table["person_tasks"],
            "robot's tasks": table["robot_tasks"],
        }
    )
    episodes = int(table["episodes"].max())
    sentences = []
    most = int(table["people"].max())
    for layout in dict.fromkeys(table["layout"]):
        part = table[(table["layout"] == layout) & (table["people"] == most)]
        robots = part[part["team"].map(lambda t: teams.get(t).has_robot)]
        if robots.empty:
            continue
        ranked = robots.sort_values("total_time")
        best = ranked.iloc[0]
        apart = len(ranked) > 1 and best["total_time_high"] < ranked.iloc[1]["total_time_low"]
        alone = part[~part["team"].map(lambda t: teams.get(t).has_robot)]
        versus = (
            f" against {alone.iloc[0]['total_time']:.2f} for the people alone" if len(alone) else ""
        )
        sentences.append(
            f"on {layout} with {most} people {best['label']} is the fastest robot team "
            f"({_interval(best['total_time'], best['total_time_low'], best['total_time_high'])}"
            f" steps{versus}, {best['collisions']:.2f} collisions an episode; its interval "
            + ("lies below the next robot team's)" if apart else "overlaps the next one's)")
        )
    return [
        "## Several people and one robot",
        "",
        f"{episodes} episodes per layout, number of people and team (random order, "
        "collision cost 1); the people share the task list, the ATE-POMDP (D) robot keeps "
        "one belief per person and picks a task none of them does. Means per episode with "
        "95% intervals; tasks per person in the people's order. Rows: `people.parquet`.",
        "",
        *markdown_table(shown),
        "",
        f"![people]({figure.relative_to(out)})",
        "",
        "What it shows: " + ("; ".join(sentences) or "no robot team ran") + ".",
        "",
    ]


def write_studies_report(out: str | Path) -> Path:
    """Write OUT/report.md (and its tables and figures) for the studies complete in OUT."""
    out = Path(out)
    sections: list[str] = []
    found = []
    for name in (
        GeneralisationStudy.name,
        ScalingStudy.name,
        RobustnessStudy.name,
        PeopleStudy.name,
    ):
        path = out / f"{name}.parquet"
        if not path.is_file():
            if (out / name).is_dir():
                sections += [
                    f"## {name}",
                    "",
                    "Not complete yet: run `atepomdp studies` again with the same options.",
                    "",
                ]
            continue
        results = read_results(path)
        found.append(name)
        if name == ScalingStudy.name:
            sections += scaling_section(out, results, ScalingStudy(**_parameters(out, name)))
        elif name == RobustnessStudy.name:
            sections += robustness_section(out, results)
        elif name == PeopleStudy.name:
            sections += people_section(out, results)
        else:
            sections += generalisation_section(out, results)
    head = [
        "# Studies at scale",
        "",
        "Studies: " + (", ".join(found) if found else "none complete yet") + ".",
        "",
    ]
    return _io.write_text(out / "report.md", "\n".join(head + sections).rstrip() + "\n")


def _parameters(out: Path, name: str) -> dict[str, Any]:
    """A study's parameters from its manifest, as its dataclass takes them (lists that
    were tuples become tuples again)."""
    manifest = json.loads((out / name / "manifest.json").read_text(encoding="utf-8"))
    return {
        key: tuple(tuple(v) if isinstance(v, list) else v for v in value)
        if isinstance(value, list)
        else value
        for key, value in manifest["parameters"].items()
    }
