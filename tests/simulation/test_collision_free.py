"""Episodes without a collision never meet the collision cost, so `simulate` may take
them from any other cost's run (``collision_free``): the frames must be those of a run
from scratch, at every cost, and only collision-free episodes may be held."""

from __future__ import annotations

from typing import Any

import pandas as pd
import pytest

from atepomdp import layouts
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import SimulationConfig, episode_rows

COSTS = (0, 1, 4, 9)


@pytest.mark.parametrize("team", ["random", "distance"])
def test_reused_episodes_give_the_frames_of_a_run_from_scratch(team: str) -> None:
    """Random and Distance collide in some episodes and not in others: with one store
    shared over the costs every frame is the one simulated alone, and the store holds
    exactly the episodes whose collisions are 0 (the same ones at every cost)."""
    held: dict[int, list[dict[str, Any]]] = {}
    free_at: dict[int, set[int]] = {}
    for cost in COSTS:
        alone = simulate("sample", team=team, episodes=12, seed=3, collision_cost=cost)
        shared = simulate(
            "sample", team=team, episodes=12, seed=3, collision_cost=cost, collision_free=held
        )
        pd.testing.assert_frame_equal(shared, alone)
        per_episode = alone.groupby("episode")["collisions"].first()
        free_at[cost] = set(per_episode.index[per_episode == 0])
    assert len({frozenset(s) for s in free_at.values()}) == 1  # the cost changes none
    assert set(held) == free_at[COSTS[0]]
    assert 0 < len(held) < 12  # some episodes collided, some did not: both paths ran


def test_held_episodes_are_taken_as_they_are() -> None:
    """An episode in the store is not simulated: its rows come back as held (a planted
    row shows it), as copies that a caller may change without changing the store."""
    layout = layouts.load("sample")
    config = SimulationConfig(team="none", episodes=2, seed=0)
    held: dict[int, list[dict[str, Any]]] = {}
    episode_rows(layout, config, collision_free=held)
    assert sorted(held) == [0, 1]  # a team without a robot never collides
    held[1] = [dict(held[1][0], total_time=999)]
    rows = episode_rows(layout, config, collision_free=held)
    assert [r["total_time"] for r in rows][1] == 999
    rows[1]["total_time"] = 5
    assert held[1][0]["total_time"] == 999


def test_a_trace_or_hook_runs_every_episode() -> None:
    """With a trace or an after-episode hook every episode is run (they need its world),
    so a planted row is not taken."""
    layout = layouts.load("sample")
    config = SimulationConfig(team="none", episodes=2, seed=0)
    held: dict[int, list[dict[str, Any]]] = {}
    first = episode_rows(layout, config, collision_free=held)
    held[0] = [dict(held[0][0], total_time=999)]
    seen: list[int] = []
    hooked = episode_rows(
        layout, config, collision_free=held, after_episode=lambda e, w, t: seen.append(e)
    )
    traced = episode_rows(layout, config, collision_free=held, trace=[])
    assert seen == [0, 1]
    assert hooked == first and traced == first
