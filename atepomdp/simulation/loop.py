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
the same orders and the same seed gives identical frames; the person models draw from
``[seed, e, 2, i]`` (person i) and ``[seed, e, 3]`` (the noisy sensor) alone. With
several people (`SimulationConfig.people`) the robots see each one (`View.sights`), and
a collision warns the person whose claim it hit.

What to simulate is a `SimulationConfig` (team, belief, order, episodes, seed, collision
cost, Distance's threshold, how the ATE models are solved, location observations: the
robot's models are built with (move, cell) observations and it observes the person's
move with the cell the person then stands in; everything else is unchanged).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from atepomdp import layouts
from atepomdp.ate.beliefs import BELIEFS
from atepomdp.ate.build import STAY
from atepomdp.ate.planning import STRATEGIES
from atepomdp.behaviours import Behaviours, learn_behaviours
from atepomdp.errors import SimulationError
from atepomdp.gridworld import Move
from atepomdp.layouts import Layout
from atepomdp.simulation import teams
from atepomdp.simulation.metrics import episode_frame
from atepomdp.simulation.people import Person, PersonModel, noisy
from atepomdp.simulation.robots.ate import DEFAULT_TIMING, TIMINGS
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.teams import Banks
from atepomdp.simulation.world import ORDERS, Body, Sight, View, World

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
    people: int = 1  # the people the robot works with (the Human team's helper aside)
    person: str = "learned"  # how they walk (`people.PersonModel`)
    robust: bool = False  # ATE teams: models of the person model's paths, pauses, sensor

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
        model = self.person_model
        if self.people < 1:
            raise SimulationError(f"people must be at least 1, not {self.people}")
        if self.people > 1 and not team.crowd:
            crowds = ", ".join(t.name for t in teams.teams(lambda t: t.crowd))
            raise SimulationError(
                f"{team.label} works with one person only (with several: {crowds})"
            )
        if self.people > 1 and self.order != "random" and team.has_robot:
            raise SimulationError(
                f"with several people {team.label} runs in random order only: its robot "
                "cannot tell whose turn an arranged order's next task is"
            )
        if self.people > 1 and team.ate and self.timing != DEFAULT_TIMING:
            raise SimulationError(
                f"the robot of several people acts with the {DEFAULT_TIMING} timing only"
            )
        if self.robust and (not team.ate or team.full):
            raise SimulationError(
                f"robust models are for the per-perspective ATE teams, not {self.team!r}"
            )
        if self.location_observations and not model.learned:
            raise SimulationError(
                "location observations need the learned person (a pause or a noisy move "
                "has no cell to pair it with)"
            )

    @property
    def person_model(self) -> PersonModel:
        """The people's `PersonModel` (SimulationError for a name it does not know)."""
        return PersonModel.parse(self.person)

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


@dataclass(frozen=True)
class Turn:
    """What one teammate did in one step: its kind of step (think, act, warn, idle), the
    trace's description, the move's label when it acted, the task it selected (a claim,
    or the task its selection collided on) and whether that selection collided."""

    name: str
    kind: str
    what: str
    move: str | None = None
    task: str | None = None
    collided: bool = False


@dataclass(frozen=True)
class StepResult:
    """One step of an episode: every teammate's turn in order, and the world's events."""

    t: int
    turns: tuple[Turn, ...]
    events: tuple[tuple[int, str, str, str], ...]

    @property
    def line(self) -> str:
        """The step's line of ``--trace``."""
        return f"{self.t:4d} | " + " | ".join(
            f"{turn.name}: {turn.kind} {turn.what}".rstrip() for turn in self.turns
        )


class Episode:
    """One episode, a step at a time: `step()` runs step t for every teammate (the people
    first, in team order, then the robots) until `done`; `rows()` gives its results.

    `run_episode` drives it to the end; a caller whose person is a `Participant` sets the
    participant's action before each step, from `person_turn` and `options`.
    """

    def __init__(
        self,
        world: World,
        team: list[Teammate],
        start: str,
        rng: np.random.Generator,
        collision_cost: int = 1,
        walks: Sequence[int] = (0,),
    ) -> None:
        """``walks`` seeds what the person models draw: person i's pauses, detours and
        paths from ``default_rng([*walks, 2, i])``, the noisy sensor from ``[*walks, 3]``
        (the learned person draws nothing from them)."""
        if collision_cost < 0:
            raise SimulationError(f"the collision cost must be >= 0, not {collision_cost}")
        world.collision_cost = collision_cost
        self.world = world
        self.team = team
        self.start = start
        self.collision_cost = collision_cost
        cell = world.layout.cell_of(start)
        bodies = {mate.name: Body(mate.name, cell, start) for mate in team}
        self.people = [m for m in team if m.kind == "person"]
        self.robots = [m for m in team if m.kind != "person"]
        for mate in team:
            if isinstance(mate, Person):
                walk = np.random.default_rng([*walks, 2, self.people.index(mate)])
                mate.begin(world, bodies[mate.name], rng, walk)
            else:
                mate.begin(world, bodies[mate.name], rng)
        self.sensor = np.random.default_rng([*walks, 3])
        self.person = self.people[0]
        self.counts: dict[str, Counter[str]] = {mate.name: Counter() for mate in team}
        self.done_by: dict[str, list[str]] = {mate.name: [] for mate in team}
        self.warning = {mate.name: 0 for mate in self.people}
        self.collisions = 0
        self.t = 0  # the last step run

    @property
    def done(self) -> bool:
        """Whether every task is completed (the episode ended in step `t`)."""
        return self.world.done

    def person_turn(self, mate: Teammate) -> str:
        """What a person does in the next step: ``warn`` (a warning is owed), ``act`` (it
        holds a task), ``idle`` (nothing left to claim) or ``think`` (it selects a task)."""
        body = mate.body
        if self.warning[mate.name] > 0:
            return "warn"
        if body.busy:
            return "act"
        view = View(self.world.t, self.world, body, None, body.cell, body.cell, body.place, 0)
        return "idle" if mate.idle(view) else "think"

    def options(self, mate: Teammate) -> list[str]:
        """What a person may choose in the next step: the tasks it may select when it
        thinks (the free ones; in arranged order the next of the order), the moves when it
        acts (``collect`` only on its task's object), nothing when it warns or idles."""
        turn = self.person_turn(mate)
        world = self.world
        if turn == "think":
            if world.arranged:
                task = world.next_in_order()
                return [task] if task is not None else []
            return world.free()
        if turn == "act":
            body = mate.body
            assert body.task is not None
            moves = [m.label for m in Move if m != Move.COLLECT]
            return (
                [*moves, Move.COLLECT.label]
                if body.cell == world.layout.objects[body.task]
                else moves
            )
        return []

    def step(self) -> StepResult:
        """Run the next step for every teammate; SimulationError once the episode is over."""
        if self.done:
            raise SimulationError(f"the episode ended in step {self.t}")
        if self.t >= MAX_STEPS:
            raise SimulationError(f"episode did not end within {MAX_STEPS} steps")
        world, people = self.world, self.people
        self.t = t = self.t + 1
        world.t = t
        first_event = len(world.events)
        turns: list[Turn] = []
        previous = {m.name: m.body.cell for m in people}
        before = {m.name: (m.body.place, m.body.progress, m.body.busy) for m in people}
        moved: dict[str, str | None] = dict.fromkeys(previous)
        for mate in people:
            turn = self._turn_of_person(mate)
            self.counts[mate.name][turn.kind] += 1
            moved[mate.name] = turn.move
            turns.append(turn)
            if world.done:
                break
        if not world.done:
            sights = tuple(
                Sight(
                    m.name,
                    noisy(moved[m.name], _noise(m), self.sensor),
                    m.body.cell,
                    previous[m.name],
                    *_person_progress(m.body, before[m.name], moved[m.name] is not None),
                )
                for m in people
            )
            first = sights[0]
            for robot in self.robots:
                view = View(
                    t,
                    world,
                    robot.body,
                    first.observation,
                    first.cell,
                    first.previous_cell,
                    first.place,
                    first.k,
                    sights,
                )
                turn = self._turn_of_robot(robot, view)
                self.counts[robot.name][turn.kind] += 1
                if turn.collided:
                    assert turn.task is not None
                    world.events.append((t, robot.name, "collision", turn.task))
                    self.collisions += 1
                    owner = world.claims.get(turn.task)
                    warns = owner if owner in self.warning else people[0].name
                    self.warning[warns] += self.collision_cost
                    robot.warned(turn.task, view)
                turns.append(turn)
                if world.done:
                    break
        return StepResult(t, tuple(turns), tuple(world.events[first_event:]))

    @property
    def closing_line(self) -> str:
        """The trace's last line: total time, collisions and resets."""
        return (
            f"     total time {self.t}, collisions {self.collisions}, "
            f"resets {sum(r.resets for r in self.robots)}"
        )

    def rows(self) -> list[dict[str, Any]]:
        """One result row per teammate (see `metrics.EPISODE_COLUMNS`), once it is done."""
        if not self.done:
            raise SimulationError(f"the episode is not over (step {self.t})")
        resets = sum(r.resets for r in self.robots)
        uncertain = sum(r.uncertain for r in self.robots)
        counts = self.counts
        return [
            {
                "teammate": mate.name,
                "role": mate.kind,
                "tasks": len(self.done_by[mate.name]),
                "thinking": counts[mate.name]["think"],
                "acting": counts[mate.name]["act"],
                "warning": counts[mate.name]["warn"],
                "idle": counts[mate.name]["idle"],
                "total_time": self.t,
                "collisions": self.collisions,
                "resets": resets,
                "uncertain": uncertain,
                "completed": ",".join(self.done_by[mate.name]),
            }
            for mate in self.team
        ]

    def _turn_of_person(self, mate: Teammate) -> Turn:
        """A person's step: warn if owed, else act on its task, else think or idle."""
        world, body = self.world, mate.body
        turn = self.person_turn(mate)
        if turn == "warn":
            self.warning[mate.name] -= 1
            return Turn(mate.name, "warn", "")
        view = View(world.t, world, body, None, body.cell, body.cell, body.place, 0)
        if turn == "act":
            task = body.task
            if isinstance(mate, Person):
                if mate.stays():
                    return Turn(
                        mate.name, "act", f"stays on the way to {task}, at {body.cell}", STAY
                    )
                mate.detours(world)
            move = world.act(body, mate.choose_move(view))
            return Turn(mate.name, "act", self._describe_move(body, task, move.label), move.label)
        if turn == "idle":
            return Turn(mate.name, "idle", "")
        task = mate.think(view)
        if task is None:  # a person always selects when something is free
            return Turn(mate.name, "think", "")
        world.claim(body, task, mate.path(world, task) if isinstance(mate, Person) else None)
        return Turn(mate.name, "think", f"-> {task}", task=task)

    def _turn_of_robot(self, robot: Teammate, view: View) -> Turn:
        """A robot's step: act on its task, else idle or think; the selection may collide."""
        world, body = self.world, robot.body
        if body.busy and robot.owed_thinking > 0:
            robot.owed_thinking -= 1  # the indicating action after a selection made at once
            return Turn(robot.name, "think", f"indicates, then does {body.task}")
        if body.busy:
            task = body.task
            move = world.act(body)
            return Turn(robot.name, "act", self._describe_move(body, task, move.label), move.label)
        if robot.idle(view) or not world.free():
            # Nothing left to claim: whoever took the last task completes it and the
            # other teammate idles (dissertation §4.1.2), so it cannot collide on it.
            return Turn(robot.name, "idle", "")
        robot.booked = "think"
        task = robot.think(view)
        note = robot.note
        kind = robot.booked
        if task is None:
            return Turn(robot.name, kind, note)
        why = world.collision(task)
        if why is not None:
            return Turn(
                robot.name, kind, f"{note} -> COLLISION on {task} ({why})", None, task, True
            )
        world.claim(body, task)
        return Turn(robot.name, kind, f"{note} -> {task}", task=task)

    def _describe_move(self, body: Body, task: str | None, label: str) -> str:
        """Record a completion (the body dropped its task) and describe the move for the trace."""
        if body.task is None:
            self.done_by[body.name].append(task or "")
            return f"{label}: {task} done at {body.cell}"
        return f"{label} towards {task}, at {body.cell}"


def run_episode(
    world: World,
    team: list[Teammate],
    start: str,
    rng: np.random.Generator,
    collision_cost: int = 1,
    trace: list[str] | None = None,
    walks: Sequence[int] = (0,),
) -> list[dict[str, Any]]:
    """Simulate one episode; one result row per teammate (see `metrics.EPISODE_COLUMNS`);
    ``walks`` seeds the person models' draws (`Episode`)."""
    episode = Episode(world, team, start, rng, collision_cost, walks)
    while not episode.done:
        result = episode.step()
        if trace is not None:
            trace.append(result.line)
    if trace is not None:
        trace.append(episode.closing_line)
    return episode.rows()


def _noise(mate: Teammate) -> float:
    """How often the robot's sensor reports a wrong move of this person."""
    return mate.model.noise if isinstance(mate, Person) else 0.0


def _person_progress(body: Body, before: tuple[str, int, bool], acted: bool) -> tuple[str, int]:
    """Where the person's current trajectory started and its moves done before this step
    (``before``: the person's place, progress and whether it held a task)."""
    place, progress, busy = before
    if acted and busy:
        return place, progress
    if body.busy:
        return body.place, body.progress
    return body.place, 0


def episode_setup(
    layout: Layout, behaviours: Behaviours, config: SimulationConfig, episode: int
) -> tuple[World, str, np.random.Generator]:
    """Episode ``episode`` of ``config``'s seed: its world (with the arranged order drawn
    for it), the start perspective, and the generator of the teammates' choices."""
    setup = np.random.default_rng([config.seed, episode, 0])
    start = layout.start_names[int(setup.integers(len(layout.start_names)))]
    arranged = [str(x) for x in setup.permutation(layout.tasks)]
    world = World(layout, behaviours, arranged, arranged=config.order == "arranged")
    return world, start, np.random.default_rng([config.seed, episode, 1])


def episode_rows(
    layout: Layout,
    config: SimulationConfig,
    *,
    behaviours: Behaviours | None = None,
    policies: Banks | None = None,
    trace: list[str] | None = None,
    after_episode: Callable[[int, World, list[Teammate]], None] | None = None,
    collision_free: dict[int, list[dict[str, Any]]] | None = None,
) -> list[dict[str, Any]]:
    """The rows `simulate` makes its frame of: one per episode and teammate
    (`metrics.EPISODE_COLUMNS`, then ``start`` and ``order_of_tasks``); the arguments are
    `simulate`'s."""
    config.check()
    behaviours = behaviours or learn_behaviours(layout)
    mates = teams.make(replace(config, belief=config.robot_belief), behaviours, policies)
    rows = []
    reuse = collision_free is not None and trace is None and after_episode is None
    for episode in range(config.episodes):
        if reuse and collision_free is not None and episode in collision_free:
            rows += [dict(row) for row in collision_free[episode]]
            continue
        world, start, play = episode_setup(layout, behaviours, config, episode)
        lines = trace if (trace is not None and episode == 0) else None
        walks = (config.seed, episode)
        ran = run_episode(world, mates, start, play, config.collision_cost, lines, walks)
        for row in ran:
            row.update(episode=episode, start=start, order_of_tasks=",".join(world.order))
        rows += ran
        if collision_free is not None and all(row["collisions"] == 0 for row in ran):
            collision_free[episode] = [dict(row) for row in ran]
        if after_episode is not None:
            after_episode(episode, world, mates)
    return rows


def simulate(
    layout: str | Layout,
    config: SimulationConfig | None = None,
    *,
    behaviours: Behaviours | None = None,
    policies: Banks | None = None,
    trace: list[str] | None = None,
    after_episode: Callable[[int, World, list[Teammate]], None] | None = None,
    collision_free: dict[int, list[dict[str, Any]]] | None = None,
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
        collision_free: the rows of episodes of this configuration at any collision cost
            that had no collision, by episode: such an episode never met the cost, so it
            is the same at every cost; those held are taken as they are (not with
            ``trace`` or ``after_episode``, which need the episode run), and every
            episode run without a collision is added.
        **options: fields of `SimulationConfig`.

    Returns:
        The frame of `metrics.EPISODE_COLUMNS` and the configuration's columns (layout,
        team, belief, order, collision_cost, seed; ``location_observations`` when on).
    """
    config = replace(config or SimulationConfig(), **options)
    config.check()
    layout = layout if isinstance(layout, Layout) else layouts.load(layout)
    belief = config.robot_belief
    rows = episode_rows(
        layout,
        config,
        behaviours=behaviours,
        policies=policies,
        trace=trace,
        after_episode=after_episode,
        collision_free=collision_free,
    )
    frame = episode_frame(rows)
    frame["layout"] = layout.name
    frame["team"] = config.team
    frame["belief"] = belief or ""
    frame["order"] = config.order
    frame["collision_cost"] = config.collision_cost
    frame["seed"] = config.seed
    if config.location_observations:
        frame["location_observations"] = True
    if config.people > 1:
        frame["people"] = config.people
    if not config.person_model.learned or config.robust:
        frame["person"] = config.person_model.name
        frame["robust"] = config.robust
    return frame
