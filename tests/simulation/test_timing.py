"""When a certain robot acts (the default `same-step`: it selects in the step its belief
becomes certain and indicates in the next), against the Sample tables' arithmetic: under
b_partial the D and S robots do 2 of the 4 tasks in every episode (tables 4.1 and 4.2:
σ 0), and S's total is its thinking + acting (table 4.1: 18.0 = 6.4 + 11.6). D thinks 5
steps for its first task (3 moves to tell the person's task apart, its indication) and 2
or 3 for its second (1 observation, or 2 where the person's two remaining trajectories
share the move it first sees). Acting after the person's turn in the step after
certainty (`next-step`) loses the last task on the order A, C, B, D: the person's
trajectories A -> B and A -> D share their first 4 moves (right), so certainty comes only
with the person's `collect` of B, after which the person takes D first."""

from __future__ import annotations

import os

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.bank import AtePolicies
from atepomdp.ate.planning import incprune
from atepomdp.behaviours import learn_behaviours
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.world import World


@pytest.fixture(scope="module")
def sample(solver_binary, tmp_path_factory):
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    cache = os.environ.get("ATEPOMDP_CACHE") or tmp_path_factory.mktemp("timing")
    solve = incprune(cache=cache, binary=str(solver_binary))
    banks = {v: AtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}
    return layout, behaviours, banks


@pytest.mark.parametrize(
    "team,order", [("ate-d", "random"), ("ate-d", "arranged"), ("ate-s", "random")]
)
def test_default_timing_splits_every_sample_episode_evenly(sample, team, order) -> None:
    layout, behaviours, banks = sample
    frame = simulate(
        layout,
        team=team,
        belief="partial",
        order=order,
        episodes=40,
        seed=7,
        behaviours=behaviours,
        policies=lambda v: banks[v],
    )
    robot = frame[frame["teammate"] == "robot"]
    assert (robot["tasks"] == 2).all()
    assert (robot["collisions"] == 0).all()
    assert (robot["total_time"] == robot["thinking"] + robot["acting"]).all()
    if team == "ate-d":
        assert set(robot["thinking"]) <= {7, 8}


def _race(sample, timing: str) -> list[dict]:
    """The episode of the order A, C, B, D under ``timing``."""
    layout, behaviours, banks = sample
    world = World(layout, behaviours, ["A", "C", "B", "D"], arranged=True)
    team = make_team("ate-d", behaviours, "partial", policies=lambda v: banks[v], timing=timing)
    return run_episode(world, team, "H", np.random.default_rng(0))


def test_next_step_loses_the_last_task_same_step_does_not(sample) -> None:
    human, robot = _race(sample, "next-step")
    assert (human["tasks"], robot["tasks"]) == (3, 1)
    human, robot = _race(sample, "same-step")
    assert (human["tasks"], robot["tasks"]) == (2, 2)
    assert robot["thinking"] == 8  # 5, then 3: the 4th move (right) is shared


def test_late_start_books_the_first_step_as_no_thinking(sample) -> None:
    same = _race(sample, "same-step")[1]
    late = _race(sample, "same-step-late-start")[1]
    assert late["total_time"] == same["total_time"]
    assert late["thinking"] == same["thinking"] - 1
    assert late["total_time"] - late["thinking"] - late["acting"] == 1
