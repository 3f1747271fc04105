"""The collision-cost sweep of §4.3: totals re-simulated at c = 0…10 and eq. 4.1's lines.

Eq. 4.1: total time = completion time + c · collisions. Its lines are drawn from the
main experiment (cost c₀, default 1): completion time = mean(total − c₀ · collisions),
slope = mean collisions. The re-simulated curves run every robot team again at each c
with the same episode seeds; teams without a robot (None, Human) never collide, so the
cost cannot change them and their c₀ episodes stand for every c.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import pandas as pd

from atepomdp.experiment.grid import Configuration
from atepomdp.simulation import teams

GROUP_KEYS: tuple[str, ...] = ("layout", "order", "team", "belief")


def sweep_grid(base: Sequence[Configuration], costs: Iterable[int]) -> list[Configuration]:
    """The robot teams' configurations at every cost other than their own."""
    cost_list = sorted(set(costs))
    return [
        config.at_cost(cost)
        for config in base
        if teams.get(config.team).has_robot
        for cost in cost_list
        if cost != config.collision_cost
    ]


def team_episodes(results: pd.DataFrame) -> pd.DataFrame:
    """One row per team episode (total time and collisions are the team's, not a teammate's)."""
    keys = [*GROUP_KEYS, "collision_cost", "episode"]
    return results.drop_duplicates(subset=keys, keep="first").reset_index(drop=True)


def simulated_curves(
    base_results: pd.DataFrame, sweep_results: pd.DataFrame, costs: Iterable[int]
) -> pd.DataFrame:
    """Mean total time and collisions per team and cost: re-simulated, teams in c₀ order."""
    cost_list = sorted(set(costs))
    episodes = team_episodes(pd.concat([base_results, sweep_results], ignore_index=True))
    rows = []
    for keys, group in episodes.groupby(list(GROUP_KEYS), sort=False):
        at_cost: dict[Any, pd.DataFrame] = dict(iter(group.groupby("collision_cost", sort=False)))
        # a team without a robot has one cost only: the cost cannot change it
        only = at_cost[group["collision_cost"].iloc[0]]
        for cost in cost_list:
            at = at_cost.get(cost, only)
            rows.append(
                dict(
                    zip(GROUP_KEYS, keys, strict=True),
                    collision_cost=cost,
                    total_time=float(at["total_time"].mean()),
                    collisions=float(at["collisions"].mean()),
                )
            )
    return pd.DataFrame(rows)


def equation_lines(base_results: pd.DataFrame, costs: Iterable[int]) -> pd.DataFrame:
    """Eq. 4.1 per team: completion + c · collisions, from the main experiment's episodes."""
    cost_list = sorted(set(costs))
    episodes = team_episodes(base_results)
    rows = []
    for keys, group in episodes.groupby(list(GROUP_KEYS), sort=False):
        completion = float(
            (group["total_time"] - group["collision_cost"] * group["collisions"]).mean()
        )
        slope = float(group["collisions"].mean())
        for cost in cost_list:
            rows.append(
                dict(
                    zip(GROUP_KEYS, keys, strict=True),
                    collision_cost=cost,
                    completion=completion,
                    collisions=slope,
                    total_time=completion + cost * slope,
                )
            )
    return pd.DataFrame(rows)


def crossing_cost(line_a: tuple[float, float], line_b: tuple[float, float]) -> float | None:
    """The cost c ≥ 0 above which line a (completion, slope) beats line b; None if never.

    Returns 0.0 when a is already better at c = 0 and stays better.
    """
    (ca, sa), (cb, sb) = line_a, line_b
    if sa == sb:
        return 0.0 if ca < cb else None
    c = (ca - cb) / (sb - sa)
    if sa < sb:  # a grows slower: better for every c above the crossing
        return max(c, 0.0)
    return None  # a grows faster: it can only be better below the crossing
