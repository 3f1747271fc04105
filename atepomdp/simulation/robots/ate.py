"""The robots that think with ATE-POMDPs: one belief tracker, two ways to start a phase.

`BeliefRobot` is what both share: Algorithm 5 inside the robot's thinking component. Each
think step it acts on the solved policy at its current belief; ``wait`` observes the
person's move of this step (none when the person thinks, warns or idles: the belief
stays), a task action is an *indication*: D's ``human_X`` names the person's task X (X
leaves its list and it picks a task itself in the same step: the nearest in random order,
the next after X in arranged order), S's ``assist_X`` is the task X it does itself, the
person's being the most likely task of its belief. An observation its belief cannot
explain is a *reset*. After a collision it picks again (nearest / next in order) in the
warning step; D, warned after inferring a task the person neither did nor does,
re-initialises the model of the person's true perspective instead (a reset). With
``location_observations`` its models observe (move, cell) and so does it (``left_r2c1``);
the bank's models must agree (SimulationError otherwise).

They differ in how a thinking phase starts, and so in where their models come from:

- `AteRobot` (the dissertation's, §4.1.2): the model of the person's perspective, told by
  the simulation after each completed task (``policies.get(perspective, tasks)``: one model
  per perspective for D, per perspective and remaining tasks for S), its belief
  (``b_partial`` with the person's progress, or ``b_full``) over the tasks still in its
  list; a reset re-initialises with the model of the person's true perspective, over every
  task it has not done itself. D, done with its own task before the person has collected
  the task X it indicated, waits for that (it counts the person's moves left to X), so its
  model of X's perspective sees only moves from X.
- `FullAteRobot`: the full model of every perspective (``policies.get(tasks)``), so it
  never asks the simulation where the person is. When it stops watching to do a task it
  keeps `Whereabouts`: the trajectories its belief held and, by its own clock and the
  warnings it caused, when the person can have finished them. A thinking phase starts from
  that alone: the person still on its way (D picks again at once; S watches the way),
  standing on or walking from the object at a held trajectory's end (a belief from that
  perspective), or possibly past it (every perspective). Once its belief says the person
  has just collected an object and the policy waits, a new phase starts from that object.
  So its belief holds the person's true state while the person keeps to the modelled
  behaviours: a reset means the person left them, and it widens, without an oracle, to
  every perspective and every task it has not done itself. It knows the person did a task
  when it was certain of it at an indication; S drops the person's task only then.
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from atepomdp.ate.beliefs import BELIEFS, b_full, b_partial, on_the_way
from atepomdp.ate.model import AteModel, location_label
from atepomdp.errors import BeliefError, ImpossibleObservation, SimulationError
from atepomdp.gridworld import Move
from atepomdp.pomdp.belief import DiscreteUpdater, support
from atepomdp.pomdp.protocols import Policy, PolicyBank
from atepomdp.simulation.teammate import IndicatingRobot
from atepomdp.simulation.whereabouts import Stages, Whereabouts
from atepomdp.simulation.world import Body, View, World

#: when a robot acts on the belief that makes a task action right (see `BeliefRobot`)
TIMINGS: tuple[str, ...] = (
    "next-step",
    "same-step",
    "same-step-late-start",
    "next-step-model-step",
)
DEFAULT_TIMING = "same-step"


class BeliefRobot(IndicatingRobot):
    """A robot with a belief over an ATE-POMDP's states, acting on its solved policy.

    ``timing`` says when it acts on a belief that makes a task action right, the
    readings of the dissertation that the timing study compares:

    - ``same-step`` (the default): it selects its task in the step its belief becomes
      certain ("the robot selects tasks in the same time step when it has estimated the
      intention", l. 645) and executes the indicating action in its next step, booked as
      thinking ("will execute the indicating action in the next time step", l. 759); on
      Sample under b_partial it never loses the last task to the person (the tables'
      40 of 40 even splits) and S's totals are its thinking + acting, as in table 4.1;
    - ``next-step``: the task action is its policy's action in its next step, after the
      person's turn in that step ("The human thinks before the robot in the next time
      step", l. 761): a person who has just finished may take the task it would have
      selected;
    - ``same-step-late-start``: the same, and its first step of the episode (the person
      thinks, there is nothing to see) is not booked as thinking;
    - ``next-step-model-step``: ``next-step``, and before each later thinking phase one
      step loads the next model (booked idle).
    """

    def __init__(
        self,
        name: str,
        policies: PolicyBank[AteModel],
        belief: str = "partial",
        location_observations: bool = False,
        timing: str = DEFAULT_TIMING,
    ) -> None:
        super().__init__(name)
        if belief not in BELIEFS:
            raise SimulationError(f"belief must be 'partial' or 'full', not {belief!r}")
        if timing not in TIMINGS:
            raise SimulationError(f"unknown timing {timing!r} (timings: {', '.join(TIMINGS)})")
        self.timing = timing
        self.policies = policies
        self.belief_kind = belief
        self.variant: str = policies.variant
        self.location_observations = location_observations

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """Start from the person's start perspective (both start on the same cell)."""
        super().begin(world, body, rng)
        self.perspective = body.place
        self.model: AteModel | None = None
        self.policy: Policy | None = None
        self.b: np.ndarray | None = None
        self.inferred: str | None = None  # the person's task it inferred last
        self.seen = 0  # observations since the belief was (re-)initialised
        # (t, task action's task, the person's task it infers, that task's mass, seen)
        self.indications: list[tuple[int, str, str, float, int]] = []
        self.phases = 0  # thinking phases ended by a task action so far
        self.loaded = False  # `next-step-model-step`: the next model is loaded
        self.seen_now = False  # the last task action came after this step's observation
        self.indicated_on: tuple[int, dict[str, float]] | None = None  # (t, belief) of the last

    def think(self, view: View) -> str | None:
        """One step of Algorithm 5 inside the robot's thinking component."""
        if self.repick:
            self.repick = False
            return self._pick(self.inferred, "after the warning")
        if self.timing == "next-step-model-step" and self.phases and not self.loaded:
            self.loaded = True
            self.booked = "idle"
            self.note = "loads the next model"
            return None
        if self._waits(view):
            return None
        why = self._prepare(view)
        if why is not None:
            return self._pick(self.inferred, why)
        chosen = self._act(view)
        if chosen is None and view.t == 1 and self.timing == "same-step-late-start":
            self.booked = "idle"  # the person thinks first: nothing to see yet
        return chosen

    def _waits(self, view: View) -> bool:
        """Whether this think step only waits, with nothing of its model to observe."""
        return False

    @abstractmethod
    def _prepare(self, view: View) -> str | None:
        """Have a belief to act on (starting a thinking phase if need be); None when it
        has one, else why it picks a task without one."""

    @abstractmethod
    def _indicated(
        self, view: View, task: str, name: str, person: str, mass: dict[str, float]
    ) -> str | None:
        """What follows the task action ``name`` on ``task`` (the person's: ``person``):
        the task it selects."""

    @abstractmethod
    def _impossible(self, view: View) -> None:
        """An observation its belief cannot explain."""

    def observed(self, view: View) -> str | None:
        """What it observes this step: the person's move label, with location observations
        the pair (move, cell the person now stands in); None when the person did not act."""
        if view.observation is None or not self.location_observations:
            return view.observation
        return location_label(Move.parse(view.observation), view.person_cell)

    def _use(self, model: AteModel, policy: Policy) -> None:
        """Think with ``model`` from now on; SimulationError when it disagrees with the
        robot on location observations."""
        if model.location_observations != self.location_observations:
            built = model.location_observations
            raise SimulationError(
                f"the policy bank's models are built {'with' if built else 'without'} "
                "location observations, the robot "
                f"{'uses' if self.location_observations else 'does not use'} them"
            )
        self.model, self.policy = model, policy

    def _act(self, view: View) -> str | None:
        """Act on the policy at the current belief: observe on ``wait``, else indicate.
        With a ``same-step`` timing a belief that this step's observation makes certain
        is acted on at once, and the indicating action is owed for the next step."""
        assert self.model is not None and self.policy is not None and self.b is not None
        action = int(self.policy.action(self.b))
        same_step = self.timing.startswith("same-step")
        self.seen_now = False  # whether the belief already holds this step's move
        if action == AteModel.WAIT:
            self._wait(view)
            if not same_step or self.b is None or self.policy is None:
                return None
            action = int(self.policy.action(self.b))
            if action == AteModel.WAIT:
                return None
            self.seen_now = True
        chosen = self._task_action(view, action)
        if same_step and chosen is not None:
            self.owed_thinking = 1
        return chosen

    def _task_action(self, view: View, action: int) -> str | None:
        """Take the policy's task action: record it as an indication and select."""
        assert self.model is not None and self.b is not None
        self.phases += 1
        self.loaded = False
        task = self.model.task_of(action)
        assert task is not None
        name = self.model.pomdp.actions[action]
        mass = self._mass()
        self.indicated_on = (view.t, mass)
        person = task if self.variant == "D" else self._most_likely()
        self.indications.append((view.t, task, person, mass[person], self.seen))
        if not self._certain(action):
            self.uncertain += 1
        return self._indicated(view, task, name, person, mass)

    def _certain(self, action: int) -> bool:
        """Whether the task action is right in every state its belief holds (D: the
        person's task is X; S: X is the dissertation's choice, whatever the person does)."""
        assert self.model is not None and self.b is not None
        held = np.flatnonzero(self.b > 1e-12)
        return bool(np.all(self.model.pomdp.R[action, held] == self.model.rewards.correct))

    def _pick(self, inferred: str | None, why: str) -> str | None:
        """Select a task from the list: nearest (random order) or next in order after X."""
        if self.world.arranged and inferred is not None:
            task = self.after_in_order(inferred)
        else:
            task = self.nearest()
        self.note = f"{why}; picks {task}"
        return self.select(task)

    def _wait(self, view: View) -> None:
        """``wait``: observe the person's move of this step (none when it did not act)."""
        observation = self.observed(view)
        if observation is None:
            self.note = f"wait (nothing to see); {self._describe()}"
            return
        try:
            self.b = self._update(observation)
            self.seen += 1
            self.note = f"wait, saw {observation}; {self._describe()}"
        except ImpossibleObservation:
            self._impossible(view)

    def _observe_after_reset(self, view: View, opening: str, failing: str) -> None:
        """Feed this step's observation to the re-initialised belief; the note begins with
        ``opening``, or is ``failing`` when that belief cannot explain it either."""
        observation = self.observed(view)
        assert self.b is not None and observation is not None
        try:
            self.b = self._update(observation)
            self.seen = 1
            self.note = f"{opening} {observation}; {self._describe()}"
        except ImpossibleObservation:
            self.b = None
            self.note = failing

    def _update(self, observation: str) -> np.ndarray:
        """The belief after ``wait`` and the person's move; a move the model never emits
        (no trajectory of the model uses it) is impossible too."""
        assert self.model is not None and self.b is not None
        pomdp = self.model.pomdp
        if observation not in pomdp.observations:
            raise ImpossibleObservation("wait", observation, self.b)
        return DiscreteUpdater(pomdp).update(self.b, AteModel.WAIT, observation)

    def task_belief(self) -> dict[str, float] | None:
        """Its belief over the tasks now (each task's share), or, in the step it
        indicated, the belief it indicated on; None while it holds no belief."""
        if self.model is not None and self.b is not None:
            return self._mass()
        if self.indicated_on is not None and self.indicated_on[0] == self.world.t:
            return dict(self.indicated_on[1])
        return None

    def _mass(self) -> dict[str, float]:
        """The belief held by each task's trajectories (from every perspective)."""
        assert self.model is not None and self.b is not None
        return self.model.task_mass(self.b)

    def _most_likely(self) -> str:
        """The task whose trajectories hold the most belief (ties by name)."""
        mass = self._mass()
        return min(mass, key=lambda task: (-round(mass[task], 12), task))

    def _describe(self) -> str:
        """The belief's support, for the trace."""
        assert self.model is not None and self.b is not None
        shown = support(self.b, self.model.pomdp.states)
        text = " ".join(f"{s}:{p:.2f}" for s, p in list(shown.items())[:6])
        more = f" (+{len(shown) - 6})" if len(shown) > 6 else ""
        return f"b[{self.perspective}] {text}{more}"


class AteRobot(BeliefRobot):
    """The dissertation's ATE-POMDP (D) and (S) robot: the model of the person's
    perspective (see the module).

    D's next model is of the trajectories from the object X it indicated, so the person's
    moves still on the way to X are not moves of that model: certain of the person's
    state when it indicated, the robot counts the moves left to X (and the warning steps
    its collisions cost) and, if it is done with its own task first, waits (thinking,
    nothing to observe) until the person has collected X.
    """

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """No person on its way yet."""
        super().begin(world, body, rng)
        self.person_arrives = 0  # the step D counts the person to collect its task X in

    def warned(self, task: str, view: View) -> None:
        """The person warns before it goes on: its way to X takes that much longer. D,
        warned after inferring a task the person neither did nor does, re-initialises
        the correct model instead of picking again (dissertation §4.1.2: a warning "will
        re-initialise the correct model if the previous intention was incorrect")."""
        super().warned(task, view)
        if self.person_arrives >= view.t:
            self.person_arrives += self.world.collision_cost
        if self.variant == "D" and self.inferred is not None and self._misread():
            self._reinitialise(view, self.inferred)

    def _misread(self) -> bool:
        """Whether the task it inferred last is one the person neither did nor does."""
        assert self.inferred is not None
        by = self.world.taken_by(self.inferred)
        return by is None or by == self.name

    def _reinitialise(self, view: View, wrong: str) -> None:
        """The wrongly inferred task back on its list, and the model of the person's true
        perspective over every task it has not done itself (a reset): it thinks again
        from the person's progress in the warning step, with no pick made blind."""
        if wrong not in self.todo and wrong not in self.world.completed:
            self.todo.append(wrong)
        self.repick = False
        self.person_arrives = 0
        self.inferred = None
        self._reset_to_person(view)

    def _waits(self, view: View) -> bool:
        """D with no belief yet, while the person is still on its way to X."""
        if self.variant != "D" or self.b is not None or view.t > self.person_arrives:
            return False
        self.note = f"wait: the person collects {self.inferred} in step {self.person_arrives}"
        return True

    def _arrival(self, view: View) -> int:
        """The step the person collects the task D is certain of, by its belief now (this
        step's move counted once: in the belief already, or seen but not yet fed)."""
        assert self.model is not None and self.b is not None
        moved = 0 if self.seen_now or view.observation is None else 1
        return view.t + self.model.moves_left(self.b) - moved

    def _prepare(self, view: View) -> str | None:
        """A new thinking phase starts with the model of the perspective the person is on:
        for D the object it indicated last, for S the person's true perspective (its
        assisting actions say nothing of where the person is, dissertation l. 713 and
        1137); when its list fits none of that model's trajectories the person is
        elsewhere: a reset to the true perspective."""
        if self.b is None and self.variant == "S":
            self.perspective = view.person_place
        if self.b is None and not self._initialise(view, self.perspective, reset=False):
            self.resets += 1
            if not self._initialise(view, view.person_place, reset=True):
                return "no model fits"
        return None

    def _indicated(
        self, view: View, task: str, name: str, person: str, mass: dict[str, float]
    ) -> str | None:
        """D: X leaves its list, it picks a task itself, and its next model is X's
        perspective. S: it does X; the person's task leaves its list only when its belief
        holds that task alone."""
        if self.variant == "D":
            self.person_arrives = self._arrival(view)
        self.inferred = person
        self.b = None
        if self.variant == "D":
            self.perspective = person
            if person in self.todo:
                self.todo.remove(person)
            return self._pick(task, name)
        held = [t for t, m in mass.items() if m > 1e-12]
        if len(held) == 1 and held[0] in self.todo:
            self.todo.remove(held[0])
        self.note = f"{name}: does {task}, person on {'/'.join(held)}"
        return self.select(task)

    def _initialise(self, view: View, perspective: str, reset: bool) -> bool:
        """Load the perspective's model and the initial belief; False when nothing fits.

        A normal start restricts the belief to its list; a reset to every task it has not
        done itself (its list may have lost the person's task to a wrong inference or a
        collision).
        """
        available = set(self.world.tasks) - self.own if reset else set(self.todo)
        available.discard(perspective)
        self.seen = 0
        tasks = sorted(available & set(self.world.behaviours.layout.tasks))
        if not tasks:
            self.b = None
            return False
        if self.variant == "S":
            self._use(*self.policies.get(perspective, tasks))
        else:
            self._use(*self.policies.get(perspective))
        assert self.model is not None
        self.perspective = perspective
        # a reset happens after the person's move: start from before it, then observe it
        k = view.person_k
        try:
            if self.belief_kind == "partial":
                self.b = b_partial(self.model, k, tasks)
            else:
                self.b = b_full(self.model, tasks)
        except BeliefError:
            self.b = None
            return False
        return True

    def _impossible(self, view: View) -> None:
        """The person is not where the model assumes: reset to its true perspective."""
        self._reset_to_person(view)

    def _reset_to_person(self, view: View) -> None:
        """A reset: the model of the person's true perspective over every task it has not
        done itself, fed this step's move when the person made one."""
        self.resets += 1
        place = view.person_place
        if not self._initialise(view, place, reset=True):
            self.note = f"reset to {place}: no model fits; waits"
        elif self.observed(view) is not None:
            fits_no = f"reset to {place}: {self.observed(view)} fits no trajectory"
            self._observe_after_reset(view, f"reset to {self.perspective}, saw", fits_no)


class FullAteRobot(BeliefRobot):
    """The robot of the full ATE-POMDP, with no perspective oracle (see the module)."""

    def begin(self, world: World, body: Body, rng: np.random.Generator) -> None:
        """Start believing the person is on the robot's own start cell."""
        super().begin(world, body, rng)
        self.person_did: set[str] = set()  # tasks it was certain the person was doing
        self.whereabouts = Whereabouts.standing_on([body.place], 1, world.behaviours)

    def warned(self, task: str, view: View) -> None:
        """Pick again in the warning step; the person's next steps are warnings."""
        super().warned(task, view)
        self.whereabouts = self.whereabouts.delayed(self.world.collision_cost)

    def _prepare(self, view: View) -> str | None:
        """A new thinking phase starts from its whereabouts of the person alone."""
        if self.b is not None and self._just_collected():
            # the person has collected one of the held objects and thinks now
            self.whereabouts = Whereabouts.standing_on(
                self.whereabouts_of_belief().ends, view.t, self.world.behaviours
            )
            self.b = None
        if self.b is None:
            stages = self.whereabouts.at(view.t)
            if stages.on_the_way and not stages.at_an_end:
                if self.variant == "D":
                    return f"person still on its way to {self.inferred}"
                if self._watch_the_way(view):
                    return None
            if not self._start(view, stages):
                self._reset(view, "its belief fits no trajectory")
                if self.b is None:
                    return "no belief fits"
        return None

    def _indicated(
        self, view: View, task: str, name: str, person: str, mass: dict[str, float]
    ) -> str | None:
        """Keep where the person can be; D: X leaves its list and it picks; S: it does X,
        and drops the person's task from its list only when it was certain of it."""
        held = {t for t, m in mass.items() if m > 1e-12}
        self.whereabouts = self.whereabouts_of_belief()
        self.inferred = person
        self.b = None
        if len(held) == 1:
            self.person_did.add(person)
        if self.variant == "D":
            if task in self.todo:
                self.todo.remove(task)
            return self._pick(task, name)
        if len(held) == 1 and person in self.todo:
            self.todo.remove(person)
        self.note = f"{name}: does {task}, person on {'/'.join(sorted(held))}"
        return self.select(task)

    def whereabouts_of_belief(self) -> Whereabouts:
        """Its current belief as whereabouts (the person before this step's move, or
        before the next step's when the belief already holds this one's)."""
        assert self.model is not None and self.b is not None
        t = self.world.t + (1 if self.seen_now else 0)
        return Whereabouts.from_belief(self.model, self.b, t, self.world.behaviours)

    def _just_collected(self) -> bool:
        """Whether its belief holds only trajectory ends (the person collected at the last
        observed step) and its policy waits: the belief has no future, a new phase begins."""
        assert self.model is not None and self.policy is not None and self.b is not None
        held = np.flatnonzero(self.b > 0)
        ends = _trajectory_ends(self.model)
        if not held.size or held[-1] >= len(ends):
            return False  # nothing held, or the terminal state
        return bool(ends[held].all()) and int(self.policy.action(self.b)) == AteModel.WAIT

    def _impossible(self, view: View) -> None:
        """An observation its belief cannot explain: the person left the modelled
        behaviours; widen without an oracle and observe again."""
        self._reset(view, f"{self.observed(view)} fits no modelled behaviour")
        if self.b is not None:
            why = self.note
            fits_none = f"{why}; {self.observed(view)} fits none either"
            self._observe_after_reset(view, f"{why}; saw", fits_none)

    def _possible_tasks(self) -> set[str]:
        """Tasks the person may be doing now or later: not its own, not known done."""
        return set(self.world.tasks) - self.own - self.person_did

    def _watch_the_way(self, view: View) -> bool:
        """S: the person is still on a trajectory it held; believe so (False if none fits,
        or if the way starts from several perspectives: no seeded belief says that)."""
        way = list(self.whereabouts.way)
        if len({p for p, _ in way}) != 1:
            return False
        tasks = sorted(self._possible_tasks() | {task for _, task in way})
        self.seen = 0
        self._use(*self.policies.get(tasks))
        assert self.model is not None
        k = view.person_k if self.belief_kind == "partial" else None
        try:
            self.b = on_the_way(self.model, way, k)
        except BeliefError:
            self.b = None
            return False
        self.perspective = "way"
        return True

    def _start(self, view: View, stages: Stages) -> bool:
        """The thinking phase's initial belief from its own knowledge; False if none fits.

        From the ends of the held trajectories when the person can only stand on or walk
        from one of them (one end, or for S several, all tasks of the model: beliefs the
        grid was seeded with); from every perspective when it may still be on its way as
        well, or past a further object.
        """
        tasks = self._possible_tasks()
        if stages.on_the_way:
            tasks |= {task for _, task in self.whereabouts.way}
        ordered = sorted(tasks)
        ends = list(self.whereabouts.ends)
        narrow = not stages.on_the_way and not stages.beyond
        if narrow and (len(ends) == 1 or (self.variant == "S" and set(ends) <= tasks)):
            return self._believe(view, ordered, ends)
        return self._believe_anywhere(view, ordered)

    def _reset(self, view: View, why: str) -> None:
        """The person left what it believed: count a reset and widen, without an oracle."""
        self.resets += 1
        tasks = sorted(set(self.world.tasks) - self.own)
        self._believe_anywhere(view, tasks)
        self.note = f"reset ({why}): every perspective, tasks {','.join(tasks)}"

    def _believe_anywhere(self, view: View, tasks: list[str]) -> bool:
        """`_believe` from every perspective of the model of ``tasks``."""
        if not tasks:
            self.b = None
            return False
        wide = self.policies.get(tasks)[0].perspectives
        return self._believe(view, tasks, wide)

    def _believe(self, view: View, tasks: list[str], where: list[str]) -> bool:
        """Set the model and the b_partial / b_full belief over ``tasks`` from ``where``."""
        self.seen = 0
        if not tasks:
            self.b = None
            return False
        self._use(*self.policies.get(tasks))
        assert self.model is not None
        self.perspective = "/".join(where)
        try:
            if self.belief_kind == "partial":
                self.b = b_partial(self.model, view.person_k, tasks, where)
            else:
                self.b = b_full(self.model, tasks, where)
        except BeliefError:
            self.b = None
            return False
        return True


def _trajectory_ends(model: AteModel) -> np.ndarray:
    """Per state before terminal: whether it is a trajectory's last (its object collected)."""
    lengths = [len(t) + 1 for t in model.trajectories]
    ends = np.zeros(sum(lengths), dtype=bool)
    ends[np.cumsum(lengths) - 1] = True
    return ends
