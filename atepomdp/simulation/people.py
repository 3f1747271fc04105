"""The person of the HRC simulation: picks a task from the shared list, one step to think."""

from __future__ import annotations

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
