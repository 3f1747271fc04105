"""The one interface every teammate of the HRC simulation implements (dissertation §4.1.2).

A teammate is its *thinking* component: ``think(view)`` returns the task it selects in this
step, or None when it has not chosen yet (an ATE robot's ``wait``, a Distance robot that
has not seen the person commit). ``idle(view)`` says it has nothing left to choose from.
``warned(task, view)`` tells a robot its selection collided. The *acting* component is the
same for everyone and lives in the loop (`World.act`): one move of the chosen task's
trajectory per step, or the move ``choose_move(view)`` returns (a participant's own). A
new robot is a new class (`atepomdp.simulation.robots`) and a line in the team registry
(`atepomdp.simulation.teams`), not a new branch in the loop.

Each think leaves a one-line ``note`` (what it saw, believed, chose) for ``--trace``, and
may say how the step is booked (``booked``): ``think`` (thinking time, the default),
``warn`` (a re-pick in the warning step that the dissertation does not count as thinking:
the robot's share of the warning) or ``idle`` (a step in which a timing rule has it do
nothing). A robot that selects a task may owe thinking steps before it acts
(``owed_thinking``: an indicating action executed in the step after its selection).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable
from typing import ClassVar

import numpy as np

from atepomdp.gridworld import Move, manhattan
from atepomdp.simulation.world import Body, View, World


class Teammate(ABC):
    """One member of a team: a person or a robot, defined by how it thinks."""

    kind: ClassVar[str] = "robot"

    def __init__(self, name: str) -> None:
        self.name = name
        self.note = ""
        self.resets = 0
        self.uncertain = 0  # ATE robots: task actions taken before certainty
        self.booked = "think"  # how the loop books this step's think: think, warn or idle
        self.owed_thinking = 0  # thinking steps still to spend after a selection

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """Start an episode: the teammate's body, the world and the episode's generator."""
        self.world = world
        self.body = body
        self.rng = rng
        self.note = ""
        self.resets = 0
        self.uncertain = 0
        self.owed_thinking = 0

    def idle(self, view: View) -> bool:
        """Whether there is nothing left for it to choose (it idles this step)."""
        return False

    @abstractmethod
    def think(self, view: View) -> str | None:
        """One thinking step: the selected task, or None (not chosen yet)."""

    def choose_move(self, view: View) -> Move | None:
        """The move it makes while it holds a task: None walks its task's trajectory (every
        simulated teammate); a participant chooses its own."""
        return None

    def warned(self, task: str, view: View) -> None:  # noqa: B027 - optional hook
        """Its selection of ``task`` collided; the person warns, it re-thinks next."""


class Robot(Teammate):
    """A robot with its own task list: all tasks minus those it did, inferred or was warned on."""

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """A fresh list of every task."""
        super().begin(world, body, rng)
        self.todo: list[str] = list(world.tasks)

    def idle(self, view: View) -> bool:
        """Its list is empty."""
        return not self.todo

    def nearest(self, exclude: Iterable[str | None] = ()) -> str | None:
        """The task of its list nearest to itself (Manhattan, ties by name), other than
        those in ``exclude``."""
        cells = self.world.layout.objects
        skip = set(exclude)
        options = [t for t in self.todo if t not in skip]
        if not options:
            return None
        return min(options, key=lambda t: (manhattan(self.body.cell, cells[t]), t))

    def after_in_order(self, task: str) -> str | None:
        """Arranged order: the first task of its list that comes after ``task`` in the order."""
        order = self.world.order
        return next((t for t in order[order.index(task) + 1 :] if t in self.todo), None)

    def select(self, task: str | None) -> str | None:
        """Take ``task`` off its list (it is about to be done) and return it."""
        if task is not None and task in self.todo:
            self.todo.remove(task)
        return task


class IndicatingRobot(Robot):
    """A robot that infers the person's task and selects its own: it keeps the tasks it
    selected that did not collide (``own``), and after a warning it picks again, without
    inference, in the warning step (``repick``), with no indicating action still owed."""

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """A fresh list; nothing of its own yet."""
        super().begin(world, body, rng)
        self.own: set[str] = set()
        self.repick = False

    def warned(self, task: str, view: View) -> None:
        """Pick again (without inference) in the warning step."""
        self.own.discard(task)
        self.repick = True
        self.owed_thinking = 0

    def select(self, task: str | None) -> str | None:
        """Take ``task`` off its list; it is its own unless a warning says otherwise."""
        if task is not None:
            self.own.add(task)
        return super().select(task)
