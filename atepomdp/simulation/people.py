"""The people of the HRC simulation: the simulated `Person`, who picks a task from the
shared list in one step and walks its trajectory, and the `Participant`, a real person
whose every choice is given from outside (a browser, a recording) one step at a time."""

from __future__ import annotations

from atepomdp.errors import SimulationError
from atepomdp.gridworld import Move
from atepomdp.simulation.teammate import Teammate
from atepomdp.simulation.world import View


class Person(Teammate):
    """A person: selects a task in one step from the shared list.

    Random order: uniformly among tasks neither completed nor claimed; arranged order:
    the next unclaimed task of the episode's order.
    """

    kind = "person"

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
