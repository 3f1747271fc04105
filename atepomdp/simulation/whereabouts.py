"""Where the person can be after the robot stopped watching (the full-model robot).

A full-model robot watches the person only while it thinks. When it indicates and goes to
do a task, it still knows which trajectories its belief held and how far along, and it
keeps its own clock. The person makes one move a step, thinks one step between
tasks and warns c steps after each collision. `Whereabouts` turns that knowledge into what
is possible at a later step t, stated for the person's situation *before* its move of step
t (the time the robot's belief describes before it observes that move):

- *on the way*: still on one of the held trajectories;
- *at an end*: standing on the object at a held trajectory's end, or walking from it;
- *beyond*: already past a further object (the robot cannot tell which).

Nothing here reads the simulation's ground truth: only the belief, the trajectories, the
robot's clock and the warnings it caused.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from atepomdp.ate.model import AteModel
from atepomdp.behaviours import Behaviours
from atepomdp.errors import BeliefError


@dataclass(frozen=True)
class Stages:
    """Which of the person's situations are possible at one step."""

    on_the_way: bool
    at_an_end: bool
    beyond: bool


@dataclass(frozen=True)
class Whereabouts:
    """What the robot knows of the person's progress since it last watched.

    ``way``: the (perspective, task) trajectories the person may be on; ``ends``: the objects
    at their ends (the person's next perspective). ``first_done`` / ``last_done``: the
    earliest and latest step at which the person can collect the way's object (a
    trajectory state with k = 0 may mean the person still thinks, one step later);
    ``next_done``: the earliest step it can collect a further object after that (one step
    to think, then the shortest trajectory from an end).
    """

    way: tuple[tuple[str, str], ...]
    ends: tuple[str, ...]
    first_done: int
    last_done: int
    next_done: int

    @classmethod
    def standing_on(cls, places: Iterable[str], t: int, behaviours: Behaviours) -> Whereabouts:
        """The person stands on one of ``places`` before its move of step t (it starts
        there, or collected the object in an earlier step): it thinks at t at the earliest."""
        ends = tuple(sorted(set(places)))
        return cls((), ends, t - 1, t - 1, t - 1 + _next_task(ends, behaviours))

    @classmethod
    def from_belief(
        cls, model: AteModel, b: np.ndarray, t: int, behaviours: Behaviours
    ) -> Whereabouts:
        """From a belief describing the person before its move of step t: each held state
        (P, X, k) has len - k moves left, made at steps t, t+1, … (from k = 0 perhaps one
        step later, after thinking)."""
        way: set[tuple[str, str]] = set()
        first, last = None, None
        for s in np.flatnonzero(b > 0):
            where = model.state_of(int(s))
            if where is None:
                continue
            perspective, task, k = where
            left = len(model.trajectory(perspective, task)) - k
            done = t + left - 1
            first = done if first is None else min(first, done)
            late = done + (1 if k == 0 else 0)
            last = late if last is None else max(last, late)
            way.add((perspective, task))
        if first is None or last is None:
            raise BeliefError("the belief holds no trajectory state")
        ends = tuple(sorted({task for _, task in way}))
        return cls(tuple(sorted(way)), ends, first, last, first + _next_task(ends, behaviours))

    def delayed(self, steps: int) -> Whereabouts:
        """The person warns for ``steps`` steps (a collision): everything comes later."""
        return replace(
            self,
            first_done=self.first_done + steps,
            last_done=self.last_done + steps,
            next_done=self.next_done + steps,
        )

    def at(self, t: int) -> Stages:
        """What is possible before the person's move of step t."""
        return Stages(
            on_the_way=bool(self.way) and t <= self.last_done,
            at_an_end=t > self.first_done,
            beyond=t > self.next_done,
        )


def _next_task(ends: tuple[str, ...], behaviours: Behaviours) -> int:
    """Steps from standing on an end to collecting another object: one to think, then the
    shortest trajectory from any of the ends (a large number when none leads anywhere)."""
    lengths = [len(t) for end in ends for t in behaviours.from_perspective(end)]
    return 1 + min(lengths) if lengths else 1_000_000
