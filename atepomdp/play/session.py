"""A play session: a real person beside a robot, one episode after another, a step at a
time, through the simulation's own `Episode`.

The session seats a `Participant` where the simulation seats its `Person`, sets up each
episode as `simulate` does (`episode_setup`: the same start, arranged order and robot
generator for the same seed and episode), and steps the episode once per action the
person gives. It keeps each step's record (the person's action, every turn, the robot's
belief over tasks, its indication, the events) and, when an episode ends, hands the
episode's record to ``on_record`` (the recording file) before the person sees the end.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from atepomdp.behaviours import Behaviours
from atepomdp.errors import PlayError
from atepomdp.layouts import Layout
from atepomdp.layouts.parser import format_layout
from atepomdp.simulation import teams
from atepomdp.simulation.loop import Episode, SimulationConfig, StepResult, episode_setup
from atepomdp.simulation.people import Participant
from atepomdp.simulation.robots.ate import AteRobot, BeliefRobot
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.teams import Banks

#: what a recorded person's action is when the loop decides it: a warning step, an idle step
FORCED = ("warn", "idle")


def playable_teams() -> list[str]:
    """The registered teams a participant can play in: one person and a robot."""
    return [t.name for t in teams.teams(lambda t: t.has_robot and len(t.people) == 1)]


def make_team(
    config: SimulationConfig, behaviours: Behaviours, policies: Banks | None = None
) -> list[Teammate]:
    """The participant (first) and the robot of ``config.team``; PlayError for a team a
    participant cannot play in."""
    if config.team not in playable_teams():
        teams.get(config.team)  # an unknown team: the registry's message
        raise PlayError(
            f"a participant plays beside a robot: team {config.team!r} has "
            f"{'no robot' if not teams.get(config.team).has_robot else 'two people'} "
            f"(teams: {', '.join(playable_teams())})"
        )
    return teams.make(config, behaviours, policies, observed=Participant)


def robot_of(team: list[Teammate]) -> Teammate:
    """The team's robot."""
    return next(mate for mate in team if mate.kind != "person")


def step_record(
    episode: Episode, result: StepResult, action: str | None, seconds: float | None
) -> dict[str, Any]:
    """One step as recorded: the person's action, every turn, the robot's belief over tasks
    (None while it holds none), its indication in this step, the events and the trace line."""
    robot = robot_of(episode.team)
    belief = robot.task_belief() if isinstance(robot, BeliefRobot) else None
    indication = None
    if isinstance(robot, BeliefRobot) and robot.indications:
        t, task, person, mass, seen = robot.indications[-1]
        if t == result.t:
            indication = {"task": task, "person": person, "mass": round(mass, 6), "seen": seen}
    return {
        "t": result.t,
        "action": action,
        "turns": [
            {
                "name": turn.name,
                "kind": turn.kind,
                "what": turn.what,
                "move": turn.move,
                "task": turn.task,
                "collided": turn.collided,
            }
            for turn in result.turns
        ],
        "belief": None if belief is None else {k: round(v, 6) for k, v in belief.items()},
        "indication": indication,
        "events": [[who, kind, task] for _, who, kind, task in result.events],
        "trace": result.line,
        "seconds": None if seconds is None else round(seconds, 3),
    }


class PlaySession:
    """Episodes ``0 .. config.episodes - 1`` of ``config`` with a participant as the person.

    Args:
        layout: the gridworld.
        config: team, belief, order, episodes, seed, collision cost, threshold, method.
        behaviours: the layout's trajectories the robot's models are built from.
        policies: the banks the ATE robots think with (default: solved on demand).
        on_record: called with each finished episode's record (it writes the file).
    """

    def __init__(
        self,
        layout: Layout,
        config: SimulationConfig,
        behaviours: Behaviours,
        policies: Banks | None = None,
        on_record: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        config = replace(config, belief=config.robot_belief)
        config.check()
        self.layout = layout
        self.config = config
        self.behaviours = behaviours
        self.team = make_team(config, behaviours, policies)
        self.participant = self.team[0]
        assert isinstance(self.participant, Participant)
        self.robot = robot_of(self.team)
        self.on_record = on_record
        self.records: list[dict[str, Any]] = []  # every finished episode's record
        self.index = -1
        self._begin(0)

    def prepare(self) -> int:
        """Solve before the study what the robot needs at every step of a D robot (one
        model per perspective; the full D model), so no participant waits on a solve;
        the number of models made ready. S robots' models depend on the tasks left and
        are solved when first needed (then cached)."""
        robot = self.robot
        if not isinstance(robot, BeliefRobot) or robot.variant != "D":
            return 0
        bank: Any = robot.policies
        if isinstance(robot, AteRobot):
            for perspective in self.layout.perspectives():
                bank.get(perspective)
            return len(self.layout.perspectives())
        bank.get()
        return 1

    def _begin(self, index: int) -> None:
        """Set up episode ``index`` as `simulate` sets it up."""
        self.index = index
        world, start, rng = episode_setup(self.layout, self.behaviours, self.config, index)
        self.world = world
        self.episode = Episode(world, self.team, start, rng, self.config.collision_cost)
        self.steps: list[dict[str, Any]] = []
        self.last_time = time.monotonic()

    @property
    def finished(self) -> bool:
        """Whether every episode of the session is over."""
        return self.episode.done and self.index == self.config.episodes - 1

    def turn(self) -> str:
        """What the person does next: think, act, warn or idle (`Episode.person_turn`);
        ``over`` once the episode has ended."""
        return "over" if self.episode.done else self.episode.person_turn(self.participant)

    def options(self) -> list[str]:
        """The actions the person may take next: the tasks or moves it may choose, or the
        one forced step (``warn``, ``idle``)."""
        turn = self.turn()
        if turn in FORCED:
            return [turn]
        if turn == "over":
            return []
        return self.episode.options(self.participant)

    def act(self, action: str, t: int | None = None) -> dict[str, Any]:
        """Run the next step with the person's ``action`` (a task when it thinks, a move
        when it acts, ``warn`` / ``idle`` when the loop decides); the step's record.

        ``t`` is the step the page was showing (the last step run): an action sent twice,
        or from a page out of date, is refused instead of moving the person again.
        """
        if t is not None and t != self.episode.t:
            raise PlayError(f"the page shows step {t}, the episode is at step {self.episode.t}")
        turn = self.turn()
        if turn == "over":
            raise PlayError("the episode is over: start the next one")
        options = self.options()
        if action not in options:
            raise PlayError(self._refusal(turn, action, options))
        self.participant.action = None if turn in FORCED else action  # type: ignore[attr-defined]
        result = self.episode.step()
        now = time.monotonic()
        record = step_record(self.episode, result, action, now - self.last_time)
        self.last_time = now
        self.steps.append(record)
        if self.episode.done:
            self._finish()
        return record

    def next_episode(self) -> None:
        """Start the next episode once this one is over."""
        if not self.episode.done:
            raise PlayError(f"episode {self.index + 1} is not over yet")
        if self.finished:
            raise PlayError(f"all {self.config.episodes} episodes are played")
        self._begin(self.index + 1)

    def _finish(self) -> None:
        """The episode's record, kept and handed on."""
        config = self.config
        record = {
            "format": RECORD_FORMAT,
            "layout": self.layout.name,
            "layout_text": format_layout(self.layout),
            "q_learning_seed": self.behaviours.config.seed,
            "team": config.team,
            "belief": config.belief,
            "order": config.order,
            "seed": config.seed,
            "episode": self.index,
            "collision_cost": config.collision_cost,
            "threshold": config.threshold,
            "method": config.method,
            "timing": config.timing,
            "location_observations": config.location_observations,
            "start": self.episode.start,
            "order_of_tasks": list(self.world.order),
            "steps": self.steps,
            "metrics": self.episode.rows(),
        }
        if self.on_record is not None:
            self.on_record(record)
        self.records.append(record)

    def _refusal(self, turn: str, action: str, options: list[str]) -> str:
        """Why ``action`` cannot be taken now, in the participant's words."""
        if turn == "warn":
            return "the robot collided: warn it first"
        if turn == "idle":
            return "nothing is left for you to do: wait while the robot finishes"
        if turn == "think":
            if self.world.arranged:
                return f"select the next task of the order first: {options[0]}"
            return f"select a task first ({', '.join(options)})"
        if action == "collect":
            task = self.participant.body.task
            return f"collect {task} at its object: you are not on it"
        if action in self.world.tasks:
            return f"you are doing {self.participant.body.task}: finish it first"
        return f"unknown action {action!r} (now: {', '.join(options)})"

    def state(self) -> dict[str, Any]:
        """What the page shows: the grid, both bodies, the tasks, the last steps, the
        robot's belief, and the metrics at an episode's end."""
        world = self.world
        layout = self.layout
        person = self.participant.body
        robot = self.robot.body
        tasks: dict[str, dict[str, str | None]] = {}
        for task in world.tasks:
            if task in world.completed:
                tasks[task] = {"state": "completed", "by": world.completed[task]}
            elif task in world.claims:
                tasks[task] = {"state": "claimed", "by": world.claims[task]}
            else:
                tasks[task] = {"state": "free", "by": None}
        last = self.steps[-1] if self.steps else None
        belief = None
        if isinstance(self.robot, BeliefRobot) and self.robot.model is not None:
            belief = self.robot.task_belief()
        return {
            "layout": {
                "name": layout.name,
                "rows": layout.n_rows,
                "cols": layout.n_cols,
                "objects": {k: list(v) for k, v in layout.objects.items()},
                "starts": {k: list(layout.cell_of(k)) for k in layout.start_names},
            },
            "team": {
                "name": self.config.team,
                "label": teams.get(self.config.team).label,
                "belief": self.config.belief,
                "order": self.config.order,
                "ate": teams.get(self.config.team).ate,
            },
            "episode": self.index,
            "episodes": self.config.episodes,
            "t": self.episode.t,
            "order_of_tasks": list(world.order) if world.arranged else None,
            "person": {
                "name": person.name,
                "cell": list(person.cell),
                "task": person.task,
                "turn": self.turn(),
                "options": self.options(),
                "warning": self.episode.warning[person.name],
            },
            "robot": {"name": robot.name, "cell": list(robot.cell), "task": robot.task},
            "tasks": tasks,
            "belief": belief,
            "last": last,
            "steps": self.steps[-12:],
            "done": self.episode.done,
            "metrics": self.episode.rows() if self.episode.done else None,
            "finished": self.finished,
            "collisions": self.episode.collisions,
        }


#: the first field of every episode record: its kind and version
RECORD_FORMAT = "atepomdp-play/1"
