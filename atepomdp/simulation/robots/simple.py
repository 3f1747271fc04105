"""The dissertation's two robots without a model: Random and Distance (§4.1.2).

Both follow the readings of §4.1.2 that reproduce the tables' arithmetic (the report's
fidelity section gives the evidence; scripts/distance_readings.py runs Distance's other
readings).
"""

from __future__ import annotations

import numpy as np

from atepomdp.gridworld import manhattan
from atepomdp.simulation.teammate import Robot
from atepomdp.simulation.world import Body, View, World


class RandomRobot(Robot):
    """Picks uniformly from *all* the layout's tasks, with replacement, one step per pick.

    It never shortens its list, not for warnings and not for tasks done ("continuously
    until it finds a valid task"): a pick that is completed, claimed or (arranged order)
    out of order is a collision, and it picks again in the warning step. So every thinking
    step is either a task it does or a collision: thinking = tasks + collisions in every
    episode, the identity of the dissertation's arranged-order tables.
    """

    def think(self, view: View) -> str | None:
        """Pick a task at random from every task of the layout."""
        tasks = self.world.tasks
        task = tasks[int(self.rng.integers(len(tasks)))]
        self.note = f"picks {task} from all of {','.join(tasks)}"
        return task


class DistanceRobot(Robot):
    """Infers the person's task from Manhattan distances (§4.1.2 Distance).

    The person's intention is an object whose distance from the person is *less than* the
    threshold (no condition on the distance shrinking; ties by the nearer, then by name).
    Random order: the candidates are its list, which is not updated with the inferred
    task (so it can pick tasks already done), threshold ``threshold`` (3: distance ≤ 2);
    it then picks the task of its list nearest to itself other than the inferred one.
    Arranged order: the only candidate is the next task of the order still on its list,
    inferred once the person is nearer than ``arranged_threshold`` (2: within distance
    1); the inferred task leaves its list and it picks the next one after it in the order.
    After a warning it drops the task it picked and picks again (without inference) in
    the warning step, a step that is not counted as thinking (table 4.1's thinking time
    4.00 ± 0.00 though 7 of its 20 episodes collided). With several people (random order)
    it infers a task for each one close enough to an object and picks one none of them
    heads for, once any of them is.
    """

    def __init__(self, name: str, threshold: int = 3, arranged_threshold: int = 2) -> None:
        super().__init__(name)
        self.threshold = threshold
        self.arranged_threshold = arranged_threshold

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """A fresh list, nothing inferred yet."""
        super().begin(world, body, rng)
        self.inferred: str | None = None
        self.heading: set[str] = set()  # with several people: where the others head
        self.repick = False

    def warned(self, task: str, view: View) -> None:
        """Its pick collided (and has left its list): pick again in the warning step."""
        self.repick = True

    def think(self, view: View) -> str | None:
        """Select once the person is close enough to a candidate; after a warning, pick
        again at no counted cost."""
        if self.repick:
            self.repick = False
            self.booked = "warn"
            chosen = self._choose(self.inferred)
            self.note = f"picks again after the warning: {chosen}"
            return self.select(chosen)
        inferred = self._infer(view)
        if inferred is None:
            self.note = "no object close enough yet"
            return None
        self.inferred = inferred
        if self.world.arranged:
            self.todo.remove(inferred)
        chosen = self._choose(inferred)
        self.note = f"person heads for {inferred}; picks {chosen}"
        return self.select(chosen)

    def _others(self, view: View) -> set[str]:
        """With several people: the tasks the other people head for (random order)."""
        return {
            task for sight in view.sights[1:] if (task := self._nearest_to(sight.cell)) is not None
        }

    def _infer(self, view: View) -> str | None:
        """The task it takes the person to be doing, or None while nothing is close."""
        if self.world.arranged:
            cells = self.world.layout.objects
            task = next((t for t in self.world.order if t in self.todo), None)
            if task is None or manhattan(view.person_cell, cells[task]) >= self.arranged_threshold:
                return None
            return task
        first = self._nearest_to(view.person_cell)
        self.heading = self._others(view)
        if first is None and self.heading:  # another person gives itself away first
            return min(self.heading)
        return first

    def _nearest_to(self, cell: tuple[int, int]) -> str | None:
        """The task of its list a person on ``cell`` is taken to head for: nearer than the
        threshold (the nearest, ties by name), else None."""
        cells = self.world.layout.objects
        near = [
            (distance, task)
            for task in self.todo
            if (distance := manhattan(cell, cells[task])) < self.threshold
        ]
        return min(near)[1] if near else None

    def _choose(self, inferred: str | None) -> str | None:
        """Its own task: the next after the inferred one in arranged order, else the
        nearest of its list other than those the people head for."""
        if self.world.arranged and inferred is not None:
            return self.after_in_order(inferred)
        return self.nearest(exclude={inferred, *self.heading})
