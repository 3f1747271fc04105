"""The shared state of one HRC episode: tasks, claims, completions, order, bodies.

The world is the ground truth the loop keeps. Teammates read it through a `View`, and
each promises to use only what it could know: a person sees every claim and completion
(the shared list, and the robot announces its task); a robot sees only its own list, the
person's moves and cell, and the warnings it gets.
"""

from __future__ import annotations

from dataclasses import dataclass

from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import SimulationError
from atepomdp.gridworld import Cell, Move, step
from atepomdp.layouts import Layout

#: the episode's task order: any, or the arranged order the teammates must keep
ORDERS: tuple[str, ...] = ("random", "arranged")


@dataclass
class Body:
    """The acting component's state, the same for people and robots: where and doing what."""

    name: str
    cell: Cell
    place: str  # the perspective it stands on: a start, or the object it collected last
    task: str | None = None
    trajectory: Trajectory | None = None
    progress: int = 0  # moves of the trajectory already executed

    @property
    def busy(self) -> bool:
        """Whether it holds a task (and so acts this step)."""
        return self.task is not None


@dataclass(frozen=True)
class Sight:
    """What a robot sees of one person in step t: its move label (None when it did not
    act; ``stay`` when it stood still), its cell before and after, where its current
    trajectory started and how many of its moves were done before this step."""

    name: str
    observation: str | None
    cell: Cell
    previous_cell: Cell
    place: str
    k: int


@dataclass(frozen=True)
class View:
    """What a teammate is shown at its turn in step t (the person has already moved).

    ``observation`` is the person's move label this step, None when the person thought,
    warned or idled. ``person_place`` and ``person_k`` are where the person's current
    trajectory started and how many of its moves were done before this step (the robot's
    "counting time steps" of b_partial, and the true perspective a reset re-initialises to).
    With several people ``sights`` holds what it sees of each.
    """

    t: int
    world: World
    me: Body
    observation: str | None
    person_cell: Cell
    person_previous_cell: Cell
    person_place: str
    person_k: int
    sights: tuple[Sight, ...] = ()  # every person's, the observed one (above) first


class World:
    """Tasks of one episode: who completed what, who claimed what, and the episode's order."""

    def __init__(
        self, layout: Layout, behaviours: Behaviours, order: list[str], arranged: bool
    ) -> None:
        self.layout = layout
        self.behaviours = behaviours
        self.tasks = list(layout.tasks)
        self.order = list(order)
        self.arranged = arranged
        self.completed: dict[str, str] = {}  # task -> who completed it
        self.claims: dict[str, str] = {}  # task -> who is doing it
        self.t = 0  # the current step, set by the loop
        self.collision_cost = 1  # the warning's length in steps, a rule both know; set by the loop
        self.events: list[
            tuple[int, str, str, str]
        ] = []  # (t, who, claim|complete|collision, task)

    def free(self) -> list[str]:
        """Tasks neither completed nor claimed, in name order."""
        return [t for t in self.tasks if t not in self.completed and t not in self.claims]

    def taken_by(self, task: str) -> str | None:
        """Who completed ``task`` or is doing it, None while nobody has taken it."""
        return self.completed.get(task, self.claims.get(task))

    def next_in_order(self) -> str | None:
        """The first task of the episode's order that is neither completed nor claimed."""
        return next(
            (t for t in self.order if t not in self.completed and t not in self.claims), None
        )

    def collision(self, task: str) -> str | None:
        """Why selecting ``task`` now is a collision (the dissertation's rule), or None when
        it is fine."""
        if task in self.completed:
            return "completed"
        if task in self.claims:
            return f"claimed by {self.claims[task]}"
        if self.arranged and task != self.next_in_order():
            return f"out of order (next is {self.next_in_order()})"
        return None

    def claim(self, body: Body, task: str, trajectory: Trajectory | None = None) -> None:
        """``body`` takes ``task``: its trajectory from where it stands (the learned one
        unless given) starts."""
        self.claims[task] = body.name
        self.events.append((self.t, body.name, "claim", task))
        body.task = task
        body.trajectory = trajectory or self.behaviours.of(body.place, task)
        body.progress = 0

    def act(self, body: Body, move: Move | None = None) -> Move:
        """One move of ``body``'s trajectory, or the ``move`` it chose itself (a
        participant walks its own way); `collect` completes the task."""
        assert body.trajectory is not None and body.task is not None
        trajectory = body.trajectory
        if move is None:
            move = trajectory.moves[body.progress]
            body.progress += 1
            if body.progress < len(trajectory):
                body.cell = trajectory.cells[body.progress]
            if move == Move.COLLECT:
                body.cell = trajectory.end
        else:
            target = self.layout.objects[body.task]
            if move == Move.COLLECT and body.cell != target:
                raise SimulationError(
                    f"{body.name} cannot collect {body.task} at {body.cell}: it is at {target}"
                )
            body.progress += 1
            if move != Move.COLLECT:
                body.cell = step(body.cell, move, self.layout.n_rows, self.layout.n_cols)
        if move == Move.COLLECT:
            self.completed[body.task] = body.name
            del self.claims[body.task]
            self.events.append((self.t, body.name, "complete", body.task))
            body.place = body.task
            body.task, body.trajectory, body.progress = None, None, 0
        return move

    @property
    def done(self) -> bool:
        """Whether every task is completed (the episode's end)."""
        return len(self.completed) == len(self.tasks)
