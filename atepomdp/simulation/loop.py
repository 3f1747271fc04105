"""The HRC simulation standard (dissertation §3.6.2/§4.1): the loop of one episode, and
`simulate`, which runs a team's episodes.

Discrete steps t = 1, 2, …; in each step every teammate does one thing, the people first
(in team order), then the robot: *think* (select a task), *act* (one move of the task's
trajectory; ``collect`` completes it), *warn* (the person's next c steps after the robot
selected a task that is completed, claimed by the person or, in arranged order, not the
next unclaimed one: a *collision*; the robot re-thinks in the warning step, which for
Distance is booked as the robot's share of the warning, not as thinking) or *idle*
(nothing left to choose). The episode ends in the step its last task is completed; that
step is the total time, and nobody acts after it.

Randomness: episode e uses ``default_rng([seed, e, 0])`` for its start cell and arranged
order and ``default_rng([seed, e, 1])`` for the teammates' choices, so every team meets
the same orders and the same seed gives identical frames.

What to simulate is a `SimulationConfig` (team, belief, order, episodes, seed, collision
cost, Distance's threshold, how the ATE models are solved, location observations: the
robot's models are built with (move, cell) observations and it observes the person's
move with the cell the person then stands in; everything else is unchanged).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from atepomdp import layouts
from atepomdp.ate.beliefs import BELIEFS
from atepomdp.ate.planning import STRATEGIES
from atepomdp.behaviours import Behaviours, Trajectory, learn_behaviours
from atepomdp.errors import SimulationError
from atepomdp.layouts import Layout
from atepomdp.simulation import teams
from atepomdp.simulation.metrics import episode_frame
from atepomdp.simulation.robots.ate import DEFAULT_TIMING, TIMINGS
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.teams import Banks
from atepomdp.simulation.world import ORDERS, Body, View, World

MAX_STEPS = 10_000  # a guard against a bug, far beyond any real episode


@dataclass(frozen=True)
class SimulationConfig:
    """What to simulate: a registered team, its initial belief, the order, how many
    episodes from which seed, the collision cost, and how the robots' models are made."""

    team: str = "none"
    belief: str | None = None  # ATE teams: "partial" (the default) or "full"
    order: str = "random"  # or "arranged"
    episodes: int = 20
    seed: int = 0
    collision_cost: int = 1  # steps the person warns after a collision
    threshold: int = 3  # Distance: how close the person must be to an object
    method: str = "auto"  # how ATE models are solved (`atepomdp.ate.planning.STRATEGIES`)
    binary: str | None = None  # the pomdp-solve to run (default: the vendored build)
    location_observations: bool = False  # ATE teams: observe (move, cell)
    timing: str = DEFAULT_TIMING  # ATE teams: when a certain belief is acted on (`TIMINGS`)

    def check(self) -> None:
        """SimulationError for a team, order, belief or option the simulation does not
        support."""
        team = teams.get(self.team)
        if self.order not in ORDERS:
            raise SimulationError(f"unknown order {self.order!r} (orders: {', '.join(ORDERS)})")
        if self.belief is not None and self.belief not in BELIEFS:
            raise SimulationError(f"unknown belief {self.belief!r} (beliefs: {', '.join(BELIEFS)})")
        if self.location_observations and not team.ate:
            raise SimulationError(
                f"location observations apply to the ATE teams only, not to {self.team!r}"
            )
        if self.order not in team.orders:
            raise SimulationError(
                f"{team.label} runs in random order only: it selects tasks by its own "
                "preference and cannot uphold an arranged order without certainty of the "
                "person's task (dissertation §4.1.2)"
            )
        if self.timing not in TIMINGS:
            raise SimulationError(f"unknown timing {self.timing!r} (timings: {', '.join(TIMINGS)})")
        if self.method not in STRATEGIES:
            raise SimulationError(
                f"unknown method {self.method!r} (methods: {', '.join(STRATEGIES)})"
            )
        if self.episodes < 1:
            raise SimulationError(f"episodes must be at least 1, not {self.episodes}")
        if self.collision_cost < 0:
            raise SimulationError(f"the collision cost must be >= 0, not {self.collision_cost}")

    @property
    def robot_belief(self) -> str | None:
        """The belief the team's robot starts with: b_partial unless told, none without a
        model."""
        return (self.belief or "partial") if teams.get(self.team).ate else None


def make_team(
    team: str,
    behaviours: Behaviours,
    belief: str | None = None,
    policies: Banks | None = None,
    **options: Any,
) -> list[Teammate]:
    """The teammates of ``team`` (`teams.make`), the configuration given by its fields
    (``threshold=3``, ``location_observations=True``, ...)."""
    return teams.make(SimulationConfig(team=team, belief=belief, **options), behaviours, policies)


def run_episode(
    world: World,
    team: list[Teammate],
    start: str,
    rng: np.random.Generator,
    collision_cost: int = 1,
    trace: list[str] | None = None,
) -> list[dict[str, Any]]:
    """Simulate one episode; one result row per teammate (see `metrics.EPISODE_COLUMNS`)."""
    if collision_cost < 0:
        raise SimulationError(f"the collision cost must be >= 0, not {collision_cost}")
    world.collision_cost = collision_cost
    cell = world.layout.cell_of(start)
    bodies = {mate.name: Body(mate.name, cell, start) for mate in team}
    for mate in team:
        mate.begin(world, bodies[mate.name], rng)
    people = [m for m in team if m.kind == "person"]
    robots = [m for m in team if m.kind != "person"]
    person = people[0]
    counts: dict[str, Counter[str]] = {mate.name: Counter() for mate in team}
    done_by: dict[str, list[str]] = {mate.name: [] for mate in team}
    warning = {mate.name: 0 for mate in people}
    collisions = 0
    total = 0
    for t in range(1, MAX_STEPS + 1):
        world.t = t
        lines: list[str] = []
        previous = person.body.cell
        before = (person.body.trajectory, person.body.progress)
        observation: str | None = None
        for mate in people:
            kind, what, move = _turn_of_person(world, mate, t, warning, done_by)
            counts[mate.name][kind] += 1
            if mate is person and move is not None:
                observation = move
            lines.append(f"{mate.name}: {kind} {what}".rstrip())
            if world.done:
                break
        if not world.done:
            place, k = _person_progress(person.body, before, observation is not None)
            for robot in robots:
                view = View(t, world, robot.body, observation, person.body.cell, previous, place, k)
                kind, what, collided = _turn_of_robot(world, robot, view, done_by)
                counts[robot.name][kind] += 1
                if collided:
                    world.events.append((t, robot.name, "collision", collided))
                    collisions += 1
                    warning[person.name] += collision_cost
                    robot.warned(collided, view)
                lines.append(f"{robot.name}: {kind} {what}".rstrip())
                if world.done:
                    break
        if trace is not None:
            trace.append(f"{t:4d} | " + " | ".join(lines))
        if world.done:
            total = t
            break
    else:
        raise SimulationError(f"episode did not end within {MAX_STEPS} steps")
    if trace is not None:
        trace.append(
            f"     total time {total}, collisions {collisions}, "
            f"resets {sum(r.resets for r in robots)}"
        )
    resets = sum(r.resets for r in robots)
    uncertain = sum(r.uncertain for r in robots)
    return [
        {
            "teammate": mate.name,
            "role": mate.kind,
            "tasks": len(done_by[mate.name]),
            "thinking": counts[mate.name]["think"],
            "acting": counts[mate.name]["act"],
            "warning": counts[mate.name]["warn"],
            "idle": counts[mate.name]["idle"],
            "total_time": total,
            "collisions": collisions,
            "resets": resets,
            "uncertain": uncertain,
            "completed": ",".join(done_by[mate.name]),
        }
        for mate in team
    ]


def _turn_of_person(
    world: World, mate: Teammate, t: int, warning: dict[str, int], done_by: dict[str, list[str]]
) -> tuple[str, str, str | None]:
    """A person's step: warn if owed, else act on its task, else think or idle.

    Returns the kind of step, a description, and the move's label when it acted.
    """
    body = mate.body
    if warning[mate.name] > 0:
        warning[mate.name] -= 1
        return "warn", "", None
    if body.busy:
        task = body.task
        move = world.act(body)
        return "act", _describe_move(body, task, move.label, done_by), move.label
    view = View(t, world, body, None, body.cell, body.cell, body.place, 0)
    if mate.idle(view):
        return "idle", "", None
    task = mate.think(view)
    if task is None:  # a person always selects when something is free
        return "think", "", None
    world.claim(body, task)
    return "think", f"-> {task}", None


def _turn_of_robot(
    world: World, robot: Teammate, view: View, done_by: dict[str, list[str]]
) -> tuple[str, str, str | None]:
    """A robot's step: act on its task, else idle or think; the selection may collide."""
    body = robot.body
    if body.busy and robot.owed_thinking > 0:
        robot.owed_thinking -= 1  # the indicating action after a selection made at once
        return "think", f"indicates, then does {body.task}", None
    if body.busy:
        task = body.task
        move = world.act(body)
        return "act", _describe_move(body, task, move.label, done_by), None
    if robot.idle(view) or not world.free():
        # Nothing left to claim: whoever took the last task completes it and the
        # other teammate idles (dissertation §4.1.2), so it cannot collide on it.
        return "idle", "", None
    robot.booked = "think"
    task = robot.think(view)
    note = robot.note
    kind = robot.booked
    if task is None:
        return kind, note, None
    why = world.collision(task)
    if why is not None:
        return kind, f"{note} -> COLLISION on {task} ({why})", task
    world.claim(body, task)
    return kind, f"{note} -> {task}", None


def _describe_move(body: Body, task: str | None, label: str, done_by: dict[str, list[str]]) -> str:
    """Record a completion (the body dropped its task) and describe the move for the trace."""
    if body.task is None:
        done_by[body.name].append(task or "")
        return f"{label}: {task} done at {body.cell}"
    return f"{label} towards {task}, at {body.cell}"


def _person_progress(
    body: Body, before: tuple[Trajectory | None, int], acted: bool
) -> tuple[str, int]:
    """Where the person's current trajectory started and its moves done before this step."""
    trajectory, progress = before
    if acted and trajectory is not None:
        return trajectory.perspective, progress
    if body.trajectory is not None:
        return body.trajectory.perspective, body.progress
    return body.place, 0


def simulate(
    layout: str | Layout,
    config: SimulationConfig | None = None,
    *,
    behaviours: Behaviours | None = None,
    policies: Banks | None = None,
    trace: list[str] | None = None,
    after_episode: Callable[[int, World, list[Teammate]], None] | None = None,
    **options: Any,
) -> pd.DataFrame:
    """Run a team's episodes; one row per episode and teammate.

    Args:
        layout: a shipped layout's name, a layout file, or a `Layout`.
        config: what to simulate; fields given as keywords (``team="ate-d"``,
            ``episodes=5``, ...) replace its own.
        behaviours: the layout's trajectories (default: learned).
        policies: the banks the ATE robots think with, by name (default: banks solving
            with ``config.method`` through the solution cache).
        trace: collects one line per step of the first episode.
        after_episode: called as ``after_episode(episode, world, team)`` after each
            episode (a study reads the world's events and the robot's indications).
        **options: fields of `SimulationConfig`.

    Returns:
        The frame of `metrics.EPISODE_COLUMNS` and the configuration's columns (layout,
        team, belief, order, collision_cost, seed; ``location_observations`` when on).
    """
    config = replace(config or SimulationConfig(), **options)
    config.check()
    layout = layout if isinstance(layout, Layout) else layouts.load(layout)
    behaviours = behaviours or learn_behaviours(layout)
    belief = config.robot_belief
    mates = teams.make(replace(config, belief=belief), behaviours, policies)
    rows = []
    for episode in range(config.episodes):
        setup = np.random.default_rng([config.seed, episode, 0])
        start = layout.start_names[int(setup.integers(len(layout.start_names)))]
        arranged = [str(x) for x in setup.permutation(layout.tasks)]
        world = World(layout, behaviours, arranged, arranged=config.order == "arranged")
        play = np.random.default_rng([config.seed, episode, 1])
        lines = trace if (trace is not None and episode == 0) else None
        for row in run_episode(world, mates, start, play, config.collision_cost, lines):
            row.update(episode=episode, start=start, order_of_tasks=",".join(arranged))
            rows.append(row)
        if after_episode is not None:
            after_episode(episode, world, mates)
    frame = episode_frame(rows)
    frame["layout"] = layout.name
    frame["team"] = config.team
    frame["belief"] = belief or ""
    frame["order"] = config.order
    frame["collision_cost"] = config.collision_cost
    frame["seed"] = config.seed
    if config.location_observations:
        frame["location_observations"] = True
    return frame
