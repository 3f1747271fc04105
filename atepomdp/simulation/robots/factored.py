"""The ATE-POMDP (D) robot for several people: one belief per person, a task nobody does.

Each person has a tracker of its own: the D model of the perspective the robot last saw
that person on (its start, or the object it indicated for that person last), a belief
started as the dissertation's robot starts one (``b_partial`` with that person's
progress, or ``b_full``, over the tasks still on its list) and updated by that person's
moves alone; a move the belief cannot explain is a reset to the person's true
perspective, as for the one-person robot. Certainties are shared (`exclude_certain`): a
task one person is certain to be doing leaves the others' beliefs. When its policy
indicates ``human_X`` for a person, X leaves the robot's list and the tracker keeps
following that person (a new trajectory after X starts from X without a reset); after
doing its own task the robot starts that person's belief from X only once it counts the
person to have collected X (`AteModel.moves_left`). Once
every person has been indicated in this thinking phase, the robot picks the task of its
list nearest to itself, which nobody it watched is doing, in that same step, and
executes the indicating action in its next step (the default timing of `BeliefRobot`).
After a collision it picks again in the warning step, unless it had inferred for some
person a task that person neither did nor does: then, as the one-person robot, it
re-initialises the correct model (that person's true perspective) and thinks again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atepomdp.ate.beliefs import BELIEFS, b_full, b_partial
from atepomdp.ate.factored import exclude_certain, held_tasks
from atepomdp.ate.model import AteModel
from atepomdp.errors import BeliefError, ImpossibleObservation, SimulationError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.protocols import Policy, PolicyBank
from atepomdp.simulation.teammate import IndicatingRobot
from atepomdp.simulation.world import Body, Sight, View, World


@dataclass
class Tracker:
    """What the robot believes of one person: its model, policy and belief, and what it
    indicated for that person."""

    perspective: str
    model: AteModel | None = None
    policy: Policy | None = None
    b: np.ndarray | None = None
    inferred: str | None = None  # the task it indicated for this person last
    indicated: bool = False  # in this thinking phase
    seen: int = 0
    arrives: int = 0  # the step it counts this person to collect ``inferred`` in


class FactoredAteRobot(IndicatingRobot):
    """The ATE-POMDP (D) robot of several people (see the module)."""

    def __init__(self, name: str, policies: PolicyBank[AteModel], belief: str = "partial") -> None:
        super().__init__(name)
        if belief not in BELIEFS:
            raise SimulationError(f"belief must be 'partial' or 'full', not {belief!r}")
        if policies.variant != "D":
            raise SimulationError("the robot of several people indicates their tasks: D only")
        self.policies = policies
        self.belief_kind = belief

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """No person tracked yet; every one starts where the robot does."""
        super().begin(world, body, rng)
        self.trackers: dict[str, Tracker] = {}
        # (person, t, task indicated, its mass, observations seen)
        self.indications: list[tuple[str, int, str, float, int]] = []

    def think(self, view: View) -> str | None:
        """Follow every person's moves; pick once each one has been indicated."""
        if self.repick:
            self.repick = False
            task = self.select(self.nearest())
            self.note = f"after the warning; picks {task}"
            return task
        notes = []
        for sight in view.sights:
            tracker = self.trackers.setdefault(sight.name, Tracker(self.body.place))
            if tracker.b is None and view.t <= tracker.arrives:
                # still on its way to the task indicated: no move of the model from there
                notes.append(f"on its way to {tracker.inferred}")
                continue
            notes.append(self._follow(tracker, sight))
        self._share()
        for i, sight in enumerate(view.sights):
            if self._indicate(self.trackers[sight.name], sight, view.t):
                notes[i] += f", human_{self.trackers[sight.name].inferred}"
        pending = [s.name for s in view.sights if not self.trackers[s.name].indicated]
        summary = "; ".join(f"{s.name}: {n}" for s, n in zip(view.sights, notes, strict=True))
        if pending:
            self.note = f"{summary}; waits for {', '.join(pending)}"
            return None
        for tracker in self.trackers.values():
            tracker.indicated = False
            tracker.b = None
        task = self.select(self.nearest())
        self.owed_thinking = 1 if task is not None else 0
        self.note = f"{summary}; picks {task}"
        return task

    def warned(self, task: str, view: View) -> None:
        """Pick again in the warning step. The one warning may be a person still on its way
        to the task it indicated, so each such way is counted a warning longer (starting a
        belief late is safe, starting it early is not). A person it inferred a task for
        that the person neither did nor does gets the correct model instead, and the robot
        thinks again (dissertation §4.1.2: a warning "will re-initialise the correct model
        if the previous intention was incorrect")."""
        super().warned(task, view)
        for tracker in self.trackers.values():
            if tracker.arrives >= view.t:
                tracker.arrives += self.world.collision_cost
        for sight in view.sights:
            followed = self.trackers.get(sight.name)
            if followed is not None and self._misread(followed, sight.name):
                self._reinitialise(followed, sight)

    def _misread(self, tracker: Tracker, person: str) -> bool:
        """Whether the task it inferred for ``person`` last is one that person neither did
        nor does."""
        return tracker.inferred is not None and self.world.taken_by(tracker.inferred) != person

    def _reinitialise(self, tracker: Tracker, sight: Sight) -> None:
        """The wrongly inferred task back on its list unless somebody did it, and that
        person's belief reset to its true perspective, fed this step's move: no pick made
        blind, every person to be indicated again."""
        wrong = tracker.inferred
        assert wrong is not None
        if wrong not in self.todo and self.world.taken_by(wrong) is None:
            self.todo.append(wrong)
        self.repick = False
        tracker.inferred, tracker.indicated, tracker.arrives = None, False, 0
        self.resets += 1
        if not self._start(tracker, sight, sight.place, True):
            self.note = f"reset {sight.name} to {sight.place}: no model fits"
        elif sight.observation is not None and not self._observe(tracker, sight):
            self.note = f"reset {sight.name} to {sight.place}: {sight.observation} fits nothing"

    def _follow(self, tracker: Tracker, sight: Sight) -> str:
        """Have a belief of this person and feed it this step's move; what happened."""
        note = ""
        if tracker.b is None and not self._start(tracker, sight, tracker.perspective, False):
            self.resets += 1
            note = f"reset to {sight.place}; "
            if not self._start(tracker, sight, sight.place, True):
                return note + "no model fits"
        if sight.observation is None:
            return note + "nothing to see"
        try:
            tracker.b = self._update(tracker, sight.observation)
            tracker.seen += 1
            return note + f"saw {sight.observation}"
        except ImpossibleObservation:
            pass
        after = tracker.inferred if tracker.indicated else None
        if after is not None and self._start(tracker, sight, after, False):
            tracker.indicated = False  # its next task, from the one it was certain of
            if self._observe(tracker, sight):
                return note + f"done with {after}, saw {sight.observation}"
        self.resets += 1
        if self._start(tracker, sight, sight.place, True) and self._observe(tracker, sight):
            return note + f"reset to {sight.place}, saw {sight.observation}"
        tracker.b = None
        return note + f"reset to {sight.place}: {sight.observation} fits no trajectory"

    def _observe(self, tracker: Tracker, sight: Sight) -> bool:
        """Feed this step's move to a fresh belief; False when it cannot explain it."""
        assert sight.observation is not None
        try:
            tracker.b = self._update(tracker, sight.observation)
        except ImpossibleObservation:
            tracker.b = None
            return False
        tracker.seen = 1
        return True

    def _start(self, tracker: Tracker, sight: Sight, perspective: str, reset: bool) -> bool:
        """A belief of this person from ``perspective`` over the tasks still possible
        (its list; after a reset every task it has not done itself)."""
        pool = set(self.world.tasks) - self.own if reset else set(self.todo)
        others = {
            t.inferred
            for t in self.trackers.values()
            if t is not tracker and t.indicated and t.inferred is not None
        }
        tasks = sorted(pool - others - {perspective})
        tracker.seen = 0
        if not tasks:
            tracker.b = None
            return False
        model, policy = self.policies.get(perspective)
        tracker.model, tracker.policy, tracker.perspective = model, policy, perspective
        try:
            if self.belief_kind == "partial":
                tracker.b = b_partial(model, sight.k, tasks)
            else:
                tracker.b = b_full(model, tasks)
        except BeliefError:
            tracker.b = None
            return False
        return True

    def _update(self, tracker: Tracker, observation: str) -> np.ndarray:
        """The belief after ``wait`` and the person's move (impossible when the model
        never emits it)."""
        assert tracker.model is not None and tracker.b is not None
        pomdp = tracker.model.pomdp
        if observation not in pomdp.observations:
            raise ImpossibleObservation("wait", observation, tracker.b)
        return DiscreteUpdater(pomdp).update(tracker.b, AteModel.WAIT, observation)

    def _share(self) -> None:
        """Take the tasks some person is certain of out of the others' beliefs."""
        names = list(self.trackers)
        parts = [
            (t.model, t.b) if t.model is not None and t.b is not None else None
            for t in self.trackers.values()
        ]
        for name, b in zip(names, exclude_certain(parts), strict=True):
            if b is not None:
                self.trackers[name].b = b

    def _indicate(self, tracker: Tracker, sight: Sight, t: int) -> bool:
        """Act on this person's policy: ``human_X`` indicates X (X leaves the list);
        whether it did."""
        if tracker.indicated or tracker.b is None:
            return False
        assert tracker.model is not None and tracker.policy is not None
        action = int(tracker.policy.action(tracker.b))
        if action == AteModel.WAIT:
            return False
        task = tracker.model.task_of(action)
        assert task is not None
        mass = tracker.model.task_mass(tracker.b)[task]
        self.indications.append((sight.name, t, task, mass, tracker.seen))
        if held_tasks(tracker.model, tracker.b) != [task]:
            self.uncertain += 1
        tracker.inferred, tracker.indicated = task, True
        tracker.arrives = t + tracker.model.moves_left(tracker.b)
        tracker.perspective = task
        if task in self.todo:
            self.todo.remove(task)
        return True
