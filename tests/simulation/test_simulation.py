"""The HRC simulation standard against independent truths (Manhattan distances, counting).

No solver here: the ATE robots think with a rule policy bank (D: indicate once one task
holds all the belief, the behaviour the dissertation's rewards give; S: assist the most preferred
task with no belief left), so the loop and the robots' bookkeeping are tested on their own.
The solved policies are tested in test_simulation_ate.py.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from atepomdp import layouts
from atepomdp.ate import AteModel, build_ate_model
from atepomdp.errors import SimulationError
from atepomdp.gridworld import manhattan
from atepomdp.simulation import simulate, summary
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.studies import true_task
from atepomdp.simulation.world import World

PLAIN_TEAMS = ("none", "human", "random", "distance")


class _RulePolicy:
    """D: indicate a task once it holds all the belief; S: assist a task with none left."""

    def __init__(self, model: AteModel) -> None:
        self.model = model

    def action(self, b: np.ndarray) -> int:
        mass = {
            t.task: b[[self.model.state(t.task, k) for k in range(len(t) + 1)]].sum()
            for t in self.model.trajectories
        }
        if self.model.variant == "D":
            for task, m in mass.items():
                if m > 1 - 1e-9:
                    return self.model.action_of(task)
            return AteModel.WAIT
        for task in self.model.preference:
            if mass[task] < 1e-12:
                return self.model.action_of(task)
        return AteModel.WAIT


class _RuleBank:
    """A policy bank like AtePolicies, with rule policies instead of solved ones."""

    def __init__(self, behaviours, variant: str) -> None:
        self.behaviours = behaviours
        self.variant = variant

    def get(self, perspective, tasks=None):
        model = build_ate_model(self.behaviours, perspective, self.variant, tasks=tasks)
        return model, _RulePolicy(model)


def _rule_bank(behaviours):
    return lambda variant: _RuleBank(behaviours, variant)


def _walk(layout, start: str, tasks: list[str]) -> int:
    """Acting steps of one person doing ``tasks`` in turn: Manhattan + 1 (collect) each."""
    cell, total = layout.cell_of(start), 0
    for task in tasks:
        total += manhattan(cell, layout.objects[task]) + 1
        cell = layout.objects[task]
    return total


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_none_acting_time_is_the_manhattan_walk_of_its_order(sample, order):
    layout, behaviours = sample
    frame = simulate(layout, team="none", order=order, episodes=40, seed=5, behaviours=behaviours)
    for _, row in frame.iterrows():
        done = row["completed"].split(",")
        assert sorted(done) == layout.tasks
        if order == "arranged":
            assert done == row["order_of_tasks"].split(",")
        assert row["acting"] == _walk(layout, "H", done)
        assert row["thinking"] == 4 and row["total_time"] == row["acting"] + 4


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_none_mean_acting_time_tends_to_the_mean_over_all_orders(sample, order):
    layout, behaviours = sample
    walks = [_walk(layout, "H", list(p)) for p in itertools.permutations(layout.tasks)]
    mean, sd = np.mean(walks), np.std(walks)
    assert mean == 24.0  # 5 + (5 + 5 + 9 + 5 + 9 + 5 ...) averaged over the 24 orders
    n = 600
    frame = simulate(layout, team="none", order=order, episodes=n, seed=1, behaviours=behaviours)
    assert abs(frame["acting"].mean() - mean) < 4 * sd / np.sqrt(n)


@pytest.mark.parametrize("name", layouts.names())
@pytest.mark.parametrize("team", PLAIN_TEAMS)
@pytest.mark.parametrize("order", ["random", "arranged"])
def test_every_team_completes_every_task_exactly_once(name, team, order):
    layout = layouts.load(name)
    frame = simulate(layout, team=team, order=order, episodes=6, seed=2)
    for _, episode in frame.groupby("episode"):
        done = [t for c in episode["completed"] if c for t in c.split(",")]
        assert sorted(done) == layout.tasks
        assert episode["tasks"].sum() == len(layout.tasks)
        assert (episode["total_time"] >= episode["thinking"] + episode["acting"]).all()
    if team in ("none", "human"):
        assert (frame["collisions"] == 0).all() and (frame["warning"] == 0).all()


def test_human_team_splits_the_sample_evenly(sample):
    layout, behaviours = sample
    for order in ("random", "arranged"):
        frame = simulate(layout, team="human", order=order, episodes=30, behaviours=behaviours)
        assert (frame["tasks"] == 2).all() and (frame["thinking"] == 2).all()
        assert (frame["collisions"] == 0).all()


def test_random_robot_thinks_once_per_pick_and_each_collision_costs_c(sample):
    layout, behaviours = sample
    for cost in (0, 1, 3):
        frame = simulate(
            layout, team="random", episodes=30, seed=4, collision_cost=cost, behaviours=behaviours
        )
        robot = frame[frame["teammate"] == "robot"]
        human = frame[frame["teammate"] == "human"]
        # every pick either claims a task (and completes it) or collides
        assert (
            robot["thinking"].values == robot["tasks"].values + robot["collisions"].values
        ).all()
        assert (human["warning"].values == cost * human["collisions"].values).all()
    assert frame["collisions"].sum() > 0  # random picks do collide on Sample


def test_same_seed_same_frame_to_the_byte(sample):
    layout, behaviours = sample
    for team in PLAIN_TEAMS:
        a = simulate(layout, team=team, episodes=8, seed=9, behaviours=behaviours)
        b = simulate(layout, team=team, episodes=8, seed=9, behaviours=behaviours)
        assert a.to_csv(index=False) == b.to_csv(index=False)
    c = simulate(layout, team="random", episodes=8, seed=10, behaviours=behaviours)
    assert not c.equals(a)


def test_ate_s_with_arranged_order_is_refused_with_the_reason():
    with pytest.raises(SimulationError, match="random order only"):
        simulate("sample", team="ate-s", order="arranged")
    with pytest.raises(SimulationError, match="unknown team"):
        simulate("sample", team="telepath")


def test_distance_robot_with_threshold_zero_never_infers(sample):
    """Threshold 0: no distance is below it, so the robot never selects; the person does
    every task."""
    layout, behaviours = sample
    frame = simulate(layout, team="distance", episodes=10, threshold=0, behaviours=behaviours)
    for _, episode in frame.groupby("episode"):
        done = [t for c in episode["completed"] if c for t in c.split(",")]
        assert sorted(done) == layout.tasks
    assert (frame.loc[frame["teammate"] == "robot", "tasks"] == 0).all()


@pytest.mark.parametrize("belief", ["partial", "full"])
@pytest.mark.parametrize("order", ["random", "arranged"])
def test_d_robot_that_indicates_only_when_certain_is_never_wrong(sample, belief, order):
    layout, behaviours = sample
    for episode in range(12):
        team = make_team("ate-d", behaviours, belief, policies=_rule_bank(behaviours))
        setup = np.random.default_rng([3, episode, 0])
        world = World(
            layout, behaviours, list(setup.permutation(layout.tasks)), arranged=order == "arranged"
        )
        rows = run_episode(world, team, "H", np.random.default_rng([3, episode, 1]))
        robot = team[1]
        assert robot.indications, "the robot never indicated a task"
        for t, task, _, mass, seen in robot.indications:
            assert mass == pytest.approx(1.0)
            if seen:  # (a belief restricted to one task is certain before any observation)
                assert task == true_task(world, "human", t)
        # a collision can only be a race: the person claimed that task in the same step
        for t, _who, kind, task in world.events:
            if kind == "collision" and order == "random" and belief == "partial":
                assert (t, "human", "claim", task) in world.events
        assert sorted(world.completed) == layout.tasks
        assert sum(r["tasks"] for r in rows) == 4


def test_s_robot_runs_to_completion_with_rule_policies(sample):
    layout, behaviours = sample
    for belief in ("partial", "full"):
        frame = simulate(
            layout,
            team="ate-s",
            belief=belief,
            episodes=10,
            behaviours=behaviours,
            policies=_rule_bank(behaviours),
        )
        for _, episode in frame.groupby("episode"):
            done = [t for c in episode["completed"] if c for t in c.split(",")]
            assert sorted(done) == layout.tasks


def test_summary_has_mean_and_population_sigma(sample):
    layout, behaviours = sample
    frame = simulate(layout, team="human", episodes=10, behaviours=behaviours)
    table = summary(frame)
    acting = frame.loc[frame["teammate"] == "human", "acting"]
    assert table.loc[("Acting Time", "mean"), "human"] == pytest.approx(acting.mean())
    assert table.loc[("Acting Time", "σ"), "human"] == pytest.approx(acting.std(ddof=0))
    assert pd.isna(table.loc[("Total Time", "mean"), "human2"])


def test_distance_robot_infers_by_distance_below_the_threshold(sample):
    """Random order, threshold 3: at (2,1) A and C are 3 away (not below 3): nothing; at
    (2,0) both are 2: A by name, and the robot (at H, every task 4 away) picks B by name;
    A stays on its list. Arranged order ["C", "A", "D", "B"]: only C (the next task) is a
    candidate, inferred once the person is 1 away, at (3,0); it then picks A, after C."""
    from atepomdp.simulation.robots import DistanceRobot
    from atepomdp.simulation.world import Body, View

    layout, behaviours = sample

    def view(t: int, cell: tuple[int, int], before: tuple[int, int]) -> View:
        return View(t, world, robot.body, "left", cell, before, "H", 0)

    world = World(layout, behaviours, ["C", "A", "D", "B"], arranged=False)
    robot = DistanceRobot("robot", threshold=3)
    robot.begin(world, Body("robot", (2, 2), "H"), np.random.default_rng(0))
    assert robot.think(view(1, (2, 2), (2, 2))) is None
    assert robot.think(view(2, (2, 1), (2, 2))) is None
    assert robot.think(view(3, (2, 0), (2, 1))) == "B"
    assert robot.todo == ["A", "C", "D"]

    world = World(layout, behaviours, ["C", "A", "D", "B"], arranged=True)
    robot = DistanceRobot("robot", threshold=3)
    robot.begin(world, Body("robot", (2, 2), "H"), np.random.default_rng(0))
    assert robot.think(view(3, (2, 0), (2, 1))) is None  # C is 2 away
    assert robot.think(view(4, (3, 0), (2, 0))) == "A"
    assert robot.todo == ["B", "D"]
