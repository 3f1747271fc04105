"""The people of the HRC simulation: the simulated `Person`, who picks a task from the
shared list and walks it as its person model says, and the `Participant`, a real person
whose every choice is given from outside (a browser, a recording) one step at a time.

A person selects a task in one step (random order: uniformly among the free tasks;
arranged order: the next unclaimed task of the order) and then walks it. How it walks is
its `PersonModel`, named on the command line and combinable with ``+``: ``learned`` (the
default: the learned trajectory, exactly the dissertation's person), ``any-shortest`` (a
uniformly random shortest path, drawn when it claims the task), ``pauses:P`` (in each
step of its task, with probability P it stands still; the robot sees ``stay``),
``detours:E`` (with probability E a random move off its path, after which it walks a
shortest path to the task from where it is) and ``noisy-sensor:Q`` (the robot sees a
wrong move with probability Q). Their draws come from generators of their own, so the
learned person draws nothing new and its episodes are those of before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atepomdp.ate.build import STAY
from atepomdp.behaviours import Trajectory, walk_cells
from atepomdp.errors import SimulationError
from atepomdp.gridworld import Cell, Move, in_grid, step
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.world import Body, View, World

#: the person models by name; those with a value take it after a colon
PERSON_MODELS: tuple[str, ...] = (
    "learned",
    "any-shortest",
    "pauses:P",
    "detours:E",
    "noisy-sensor:Q",
)
_WALKS = (Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT)


@dataclass(frozen=True)
class PersonModel:
    """How a person walks its tasks and how the robot sees it (see the module)."""

    any_shortest: bool = False
    pause: float = 0.0
    detour: float = 0.0
    noise: float = 0.0

    @classmethod
    def parse(cls, text: str) -> PersonModel:
        """``learned``, ``any-shortest``, ``pauses:0.1``, ... joined with ``+``;
        SimulationError naming the models for anything else."""
        fields: dict[str, float | bool] = {}
        keys = {"pauses": "pause", "detours": "detour", "noisy-sensor": "noise"}
        for part in text.split("+"):
            name, colon, value = part.strip().partition(":")
            if name == "learned" and not colon:
                continue
            if name == "any-shortest" and not colon:
                fields["any_shortest"] = True
                continue
            if name not in keys or not colon:
                raise SimulationError(
                    f"unknown person model {part.strip()!r} in {text!r} "
                    f"(models: {', '.join(PERSON_MODELS)}, joined with +)"
                )
            try:
                number = float(value)
            except ValueError:
                number = -1.0
            if not 0.0 <= number < 1.0:
                raise SimulationError(
                    f"person model {part.strip()!r}: the probability must be a number in "
                    f"[0, 1), not {value!r}"
                )
            if keys[name] in fields:
                raise SimulationError(f"person model {text!r} names {name} twice")
            fields[keys[name]] = number
        return cls(**fields)  # type: ignore[arg-type]

    @property
    def name(self) -> str:
        """The model's canonical name: `learned`, `any-shortest+pauses:0.1`."""
        parts = ["any-shortest"] if self.any_shortest else []
        for label, value in (("pauses", self.pause), ("detours", self.detour)):
            if value:
                parts.append(f"{label}:{value:g}")
        if self.noise:
            parts.append(f"noisy-sensor:{self.noise:g}")
        return "+".join(parts) or "learned"

    @property
    def seen_wrong(self) -> float:
        """How often the robot sees a move other than the planned one: a noisy report or a
        detour (the robust models' observation noise; their paths cannot hold detours)."""
        return 1.0 - (1.0 - self.noise) * (1.0 - self.detour)

    @property
    def learned(self) -> bool:
        """Whether it is the dissertation's person (nothing drawn beyond its choices)."""
        return self == PersonModel()


LEARNED = PersonModel()


class Person(Teammate):
    """A person: selects a task in one step from the shared list, walks it as its model
    says."""

    kind = "person"

    def __init__(self, name: str, model: PersonModel = LEARNED) -> None:
        super().__init__(name)
        self.model = model

    def begin(
        self,
        world: World,
        body: Body,
        rng: np.random.Generator,
        walk: np.random.Generator | None = None,
    ) -> None:
        """Start an episode; ``walk`` draws its pauses, detours and random paths."""
        super().begin(world, body, rng)
        self.walk = walk or np.random.default_rng(0)

    def idle(self, view: View) -> bool:
        """Nothing left to claim."""
        return not view.world.free()

    def think(self, view: View) -> str | None:
        """Pick a free task."""
        world = view.world
        if world.arranged:
            task = world.next_in_order()
        else:
            free = world.free()
            task = free[int(self.rng.integers(len(free)))] if free else None
        self.note = f"picks {task}"
        return task

    def path(self, world: World, task: str) -> Trajectory | None:
        """The trajectory it walks to ``task``: a random shortest path for `any-shortest`,
        else None (the learned one)."""
        if not self.model.any_shortest:
            return None
        body = self.body
        moves = self._shortest(world, body.cell, world.layout.objects[task], random=True)
        return _trajectory(world, body.place, task, body.cell, moves)

    def stays(self) -> bool:
        """Whether it stands still in this step of its task (a pause)."""
        return bool(self.model.pause) and bool(self.walk.random() < self.model.pause)

    def detours(self, world: World) -> None:
        """Perhaps (with its detour probability) turn its next move into a random move off
        the path, followed by a shortest path to the task from the cell it reaches."""
        body = self.body
        if not self.model.detour or not self.walk.random() < self.model.detour:
            return
        assert body.trajectory is not None and body.task is not None
        trajectory, done = body.trajectory, body.progress
        planned = trajectory.moves[done]
        layout = world.layout
        options = [
            m
            for m in _WALKS
            if m is not planned and in_grid(_shifted(body.cell, m), layout.n_rows, layout.n_cols)
        ]
        move = options[int(self.walk.integers(len(options)))]
        there = step(body.cell, move, layout.n_rows, layout.n_cols)
        goal = layout.objects[body.task]
        rest = self._shortest(world, there, goal, random=self.model.any_shortest)
        moves = (*trajectory.moves[:done], move, *rest)
        start = trajectory.cells[0]
        body.trajectory = _trajectory(world, trajectory.perspective, body.task, start, moves)

    def _shortest(self, world: World, frm: Cell, to: Cell, random: bool) -> tuple[Move, ...]:
        """A shortest path and ``collect``: uniformly random among all of them, or the
        learned person's (horizontal moves first)."""
        dr, dc = to[0] - frm[0], to[1] - frm[1]
        moves = [Move.RIGHT if dc > 0 else Move.LEFT] * abs(dc)
        moves += [Move.DOWN if dr > 0 else Move.UP] * abs(dr)
        if random and moves:
            moves = [moves[int(i)] for i in self.walk.permutation(len(moves))]
        return (*moves, Move.COLLECT)


def _shifted(cell: Cell, move: Move) -> Cell:
    """The cell one move away, inside the grid or not."""
    return (cell[0] + move.delta[0], cell[1] + move.delta[1])


def _trajectory(
    world: World, perspective: str, task: str, start: Cell, moves: tuple[Move, ...]
) -> Trajectory:
    """A trajectory walked from ``start``."""
    return Trajectory(perspective, task, moves, walk_cells(world.layout, start, moves))


def noisy(observation: str | None, q: float, rng: np.random.Generator) -> str | None:
    """What a noisy sensor reports of a move: with probability ``q`` any other of the five
    moves, uniformly; pauses and silences it reports as they are."""
    if observation is None or observation == STAY or not q or not rng.random() < q:
        return observation
    others = [m.label for m in Move if m.label != observation]
    return others[int(rng.integers(len(others)))]


class Participant(Teammate):
    """A real person beside the robot: before each step the caller sets ``action``, the
    task it selects when it thinks (``"A"``) or the move it makes when it acts (``"up"``,
    ``"collect"``); it warns and idles as the loop says, whatever it was given.

    Only its choices differ from a `Person`: the loop books its steps, claims its task
    and completes it on ``collect`` at the object exactly as for the simulated person, so
    the robot meets it as it meets a person of the simulation.
    """

    kind = "person"

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.action: str | None = None

    def idle(self, view: View) -> bool:
        """Nothing left to claim."""
        return not view.world.free()

    def think(self, view: View) -> str | None:
        """The task it chose (checked against the episode's options by the caller)."""
        task = self._take()
        if task not in view.world.tasks:
            raise SimulationError(f"{self.name} selects {task!r}, which is no task")
        self.note = f"selects {task}"
        return task

    def choose_move(self, view: View) -> Move | None:
        """The move it chose."""
        return Move.parse(self._take())

    def _take(self) -> str:
        """The action given for this step (used once)."""
        if self.action is None:
            raise SimulationError(f"{self.name} was given no action for this step")
        action, self.action = self.action, None
        return action
