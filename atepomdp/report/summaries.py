"""Summaries of the experiment's episodes the report reads: per team, and the
dissertation's transcribed tables in the same shape (so the findings can test both)."""

from __future__ import annotations

import pandas as pd

from atepomdp.experiment.sweep import team_episodes

SUMMARY_KEYS = ["layout", "order", "team", "belief"]


def summarise_results(results: pd.DataFrame) -> pd.DataFrame:
    """Per team of one experiment: mean total, collisions, σ of total, robot tasks/thinking."""
    episodes = team_episodes(results)
    summary = episodes.groupby(SUMMARY_KEYS, sort=False).agg(
        total=("total_time", "mean"),
        total_sd=("total_time", lambda s: s.std(ddof=0)),
        collisions=("collisions", "mean"),
    )
    robot = (
        results[results["teammate"] == "robot"]
        .groupby(SUMMARY_KEYS, sort=False)
        .agg(robot_tasks=("tasks", "mean"), robot_thinking=("thinking", "mean"))
    )
    return summary.join(robot).reset_index()


def summarise_dissertation(tables: pd.DataFrame) -> pd.DataFrame:
    """The dissertation's tables in the shape of `summarise_results` (N/A collisions → 0)."""
    means = tables[tables["statistic"] == "mean"]
    team = means[means["teammate"] == ""].pivot_table(
        index=SUMMARY_KEYS, columns="metric", values="value", sort=False
    )
    sds = tables[(tables["statistic"] == "sd") & (tables["metric"] == "total_time")]
    sd = sds.set_index(SUMMARY_KEYS)["value"].rename("total_sd")
    robot = means[means["teammate"] == "robot"].pivot_table(
        index=SUMMARY_KEYS, columns="metric", values="value", sort=False
    )
    out = pd.DataFrame({"total": team["total_time"], "collisions": team["collisions"].fillna(0)})
    out = out.join(sd).join(
        robot[["tasks", "thinking"]].rename(
            columns={"tasks": "robot_tasks", "thinking": "robot_thinking"}
        )
    )
    return out.reset_index()


def episode_means(results: pd.DataFrame) -> pd.DataFrame:
    """Mean total time, collisions and resets per team episode, by layout/order/team/belief."""
    episodes = results.drop_duplicates([*SUMMARY_KEYS, "episode"])
    return episodes.groupby(SUMMARY_KEYS, sort=False)[["total_time", "collisions", "resets"]].mean()
