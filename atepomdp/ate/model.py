"""The ATE-POMDP (dissertation §3.5): a POMDP over the trajectories of the tasks the person
could be doing, and the bookkeeping the online phase needs to use it.

Trajectory j (moves m_1..m_L) has the states ``{name_j}_0`` (the person has not acted
yet) to ``{name_j}_L`` (after the L-th move); one absorbing ``terminal`` follows. The
dissertation's model holds the trajectories from one perspective P of the person, named
``t{i}_{X}`` (i 1-based, tasks in name order); the full model holds those of several
perspectives, named ``t{P}_{X}``, so the robot need not be told where the person stands.
Both are one `AteModel`: its `perspective` is P, or `FULL` for a model of several.

Actions: ``wait`` and one per task, ``human_X`` (D, "the person is doing X") or
``assist_X`` (S, "the robot does X"). ``wait`` advances along the trajectory (its last
state goes to terminal); a task action goes to terminal. Arriving in a state emits the
move that led there (start states and terminal emit ``none``), or with location
observations (dissertation App. B) the pair (move, cell the person then stands in), named
``left_r2c1``. Rewards: ``wait`` −1; a task action is *right* or *wrong* in each state. D:
``human_X`` is right in the states of every trajectory to X. S (the dissertation's rule,
§4.1.2): ``assist_X`` is right where X is the robot's first preference and the person is
on another task, or X is its second preference and the person is on the first (in a full
model a trajectory's perspective, a collected object, counts as taken too). Right pays
+100; wrong pays −L with L = N × (100 + horizon × 1) for the model's N non-terminal
states, so a task action taken before every state of the belief makes it right is never
optimal, under b_full as well as b_partial (`AteRewards`); terminal pays 0. γ = 1,
solved with horizon = longest trajectory + 2. The file's start belief is uniform over the
k = 0 states of the start perspectives; the online phase sets its own beliefs
(`atepomdp.ate.beliefs`).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from atepomdp.behaviours import Trajectory
from atepomdp.errors import AteError
from atepomdp.gridworld import Cell, Move
from atepomdp.pomdp.model import TabularPOMDP

VARIANTS = ("D", "S")
TERMINAL = "terminal"
NONE = "none"
FULL = "full"  # the perspective of a model holding several perspectives


@dataclass(frozen=True)
class AteRewards:
    """Reward parameters: waiting, a right task action, a wrong one.

    ``wrong=None`` (the default) is the certainty penalty: −N × (correct + horizon ×
    |wait|) for a model of N non-terminal states. Every belief the robot meets is uniform
    over its support (deterministic T and O keep it so), so a task action that is wrong
    in some of its states is wrong with probability at least 1/N and its value is below
    correct − N × (correct + horizon × |wait|) / N = −horizon × |wait|, the worst that
    waiting to the horizon can cost: the optimal policy acts only with certainty, whatever
    the initial belief. A number is used as given (the reading of ±100, under which a
    b_full policy gambles).
    """

    wait: float = -1.0
    correct: float = 100.0
    wrong: float | None = None

    def wrong_for(self, states: int, horizon: int) -> float:
        """The reward of a wrong task action in a model of ``states`` non-terminal states
        solved to ``horizon``."""
        if self.wrong is not None:
            return self.wrong
        return -states * (self.correct + horizon * abs(self.wait))


#: the ±100 reading: a wrong task action costs only as much as a right one pays, so a
#: policy may wager on the likelier task before it is certain (Appendix B's "one correct
#: and one incorrect intention" for two trajectories it cannot tell apart)
WAGERING = AteRewards(wrong=-100.0)


@dataclass(frozen=True)
class AteModel:
    """An ATE-POMDP of one perspective or of several, with its trajectories and rewards."""

    WAIT = 0  # the index of the `wait` action

    pomdp: TabularPOMDP
    variant: str
    #: one perspective: by task name; several: by perspective (starts first), then task
    trajectories: tuple[Trajectory, ...]
    starts: tuple[str, ...]  # the perspectives the file's start belief covers
    rewards: AteRewards
    preference: tuple[str, ...]  # the robot's task order (rank 0 first), the model's tasks
    perspective: str = FULL  # the perspective of the dissertation's model, or FULL
    layout: str | None = None
    location_observations: bool = False  # observations are (move, cell) pairs

    @property
    def full(self) -> bool:
        """Whether the model holds several perspectives (no perspective oracle needed)."""
        return self.perspective == FULL

    @functools.cached_property
    def tasks(self) -> list[str]:
        """The model's tasks, in name order: task action ``1 + i`` is ``tasks[i]``'s."""
        return sorted({t.task for t in self.trajectories})

    @functools.cached_property
    def perspectives(self) -> list[str]:
        """The perspectives of the trajectories, in the order they come."""
        return list(dict.fromkeys(t.perspective for t in self.trajectories))

    @property
    def name(self) -> str:
        """The model's name (its files' stem): `sample-D-H`, `7x7-S-A-BCD`, `7x7-D-full`."""
        tasks = self.tasks if self.variant == "S" else None
        return model_name(self.layout or "", self.variant, self.perspective, tasks)

    @property
    def terminal(self) -> int:
        """The index of the terminal state (the last state)."""
        return self.pomdp.n_states - 1

    @property
    def horizon(self) -> int:
        """The finite horizon to solve with: the longest trajectory + 2."""
        return max(len(t) for t in self.trajectories) + 2

    def trajectory_name(self, index: int) -> str:
        """The name of trajectory ``index`` (0-based) in state names: ``t1_A`` or ``tH_A``."""
        return trajectory_name(self.trajectories[index], index, self.full)

    def trajectory(self, perspective: str, task: str) -> Trajectory:
        """The model's trajectory from ``perspective`` to ``task``."""
        return self.trajectories[self._trajectory_index(task, perspective)]

    def state(self, task: str, k: int, perspective: str | None = None) -> int:
        """The state ``k`` moves into the trajectory to ``task`` (k = 0: not started) from
        ``perspective``, which may be left out when one trajectory leads to ``task``."""
        i = self._trajectory_index(task, perspective)
        length = len(self.trajectories[i])
        if not 0 <= k <= length:
            raise AteError(f"trajectory {self.trajectories[i]} has states k = 0..{length}, not {k}")
        return self.first_states[i] + k

    @functools.cached_property
    def first_states(self) -> tuple[int, ...]:
        """The state index of each trajectory's k = 0 state (the trajectories' states come
        one trajectory after another, k = 0 .. its length)."""
        firsts, offset = [], 0
        for t in self.trajectories:
            firsts.append(offset)
            offset += len(t) + 1
        return tuple(firsts)

    @functools.cached_property
    def _trajectories_to(self) -> dict[str, list[tuple[int, str]]]:
        """Per task, the (position, perspective) of the trajectories that lead to it."""
        found: dict[str, list[tuple[int, str]]] = {}
        for i, t in enumerate(self.trajectories):
            found.setdefault(t.task, []).append((i, t.perspective))
        return found

    def state_of(self, state: int) -> tuple[str, str, int] | None:
        """(perspective, task, k) of a trajectory state, or None for terminal."""
        offset = 0
        for t in self.trajectories:
            if state <= offset + len(t):
                return t.perspective, t.task, state - offset
            offset += len(t) + 1
        return None

    def action_of(self, task: str) -> int:
        """The index of the task action (``human_X`` / ``assist_X``) for ``task``."""
        tasks = self.tasks
        if task not in tasks:
            raise AteError(
                f"the {self.perspective} model has no task {task!r} (tasks: {', '.join(tasks)})"
            )
        return 1 + tasks.index(task)

    def task_of(self, action: int) -> str | None:
        """The task a task action names, or None for ``wait``."""
        if action == self.WAIT:
            return None
        tasks = self.tasks
        if not 1 <= action <= len(tasks):
            raise AteError(f"no action with index {action}")
        return tasks[action - 1]

    def states_of(self, task: str) -> list[int]:
        """Every state of the trajectories to ``task`` (from every perspective)."""
        out: list[int] = []
        offset = 0
        for t in self.trajectories:
            if t.task == task:
                out += range(offset, offset + len(t) + 1)
            offset += len(t) + 1
        return out

    def moves_left(self, b: np.ndarray) -> int:
        """The most moves, the collect included, that a state ``b`` holds is still from its
        trajectory's end: by then the person has collected its task, whichever it is."""
        left = 0
        for state in np.flatnonzero(b > 1e-12):
            place = self.state_of(int(state))
            if place is not None:
                perspective, task, k = place
                left = max(left, len(self.trajectory(perspective, task)) - k)
        return left

    def task_mass(self, b: np.ndarray) -> dict[str, float]:
        """The belief ``b`` holds on each task's trajectories (from every perspective)."""
        mass = dict.fromkeys(self.tasks, 0.0)
        offset = 0
        for t in self.trajectories:
            mass[t.task] += float(b[offset : offset + len(t) + 1].sum())
            offset += len(t) + 1
        return mass

    def possible_perspectives(self, available: Iterable[str] | None = None) -> list[str]:
        """Where the person can stand while tasks ``available`` remain: a start or an
        object already collected (one not available); all tasks when None."""
        left = set(self.tasks if available is None else available)
        return [p for p in self.perspectives if p not in left]

    def manifest(self) -> dict[str, Any]:
        """What a person (or a later run) needs to read the model's file, JSON-ready."""
        states = []
        for index, name in enumerate(self.pomdp.states):
            where = self.state_of(index)
            entry: dict[str, Any] = {"index": index, "name": name}
            if self.full:  # a full model names each state's perspective too
                entry["perspective"] = None if where is None else where[0]
            if where is not None:
                perspective, task, k = where
                t = self.trajectory(perspective, task)
                entry.update(
                    task=task,
                    k=k,
                    cell=list(arrival_cell(t, k)),
                    observation=self.pomdp.observations[int(np.argmax(self.pomdp.O[0, index]))],
                )
            else:
                entry.update(task=None, k=None, cell=None, observation=NONE)
            states.append(entry)
        head: dict[str, Any] = {"layout": self.layout, "perspective": self.perspective}
        if self.full:
            head.update(perspectives=self.perspectives, starts=list(self.starts))
        trajectories = []
        for i, t in enumerate(self.trajectories):
            row: dict[str, Any] = {"index": i + 1}
            if self.full:
                row.update(name=self.trajectory_name(i), perspective=t.perspective)
            row.update(
                task=t.task, moves=t.labels, cells=[list(c) for c in t.cells], explicit=t.explicit
            )
            trajectories.append(row)
        return {
            **head,
            "variant": self.variant,
            "tasks": self.tasks,
            "trajectories": trajectories,
            "states": states,
            "terminal": self.terminal,
            "actions": list(self.pomdp.actions),
            "observations": list(self.pomdp.observations),
            "rewards": asdict(self.rewards),
            "preference": list(self.preference),
            "discount": self.pomdp.discount,
            "horizon": self.horizon,
            "start": "uniform over the k = 0 states" + self._from_starts(),
            "location_observations": self.location_observations,
        }

    def _from_starts(self) -> str:
        """`` from H1, H2`` for a full model's start belief, nothing for the dissertation's."""
        return f" from {', '.join(self.starts)}" if self.full else ""

    def _trajectory_index(self, task: str, perspective: str | None) -> int:
        """0-based position of the trajectory to ``task`` (from ``perspective``)."""
        found = [
            i for i, start in self._trajectories_to.get(task, []) if perspective in (None, start)
        ]
        if len(found) == 1:
            return found[0]
        if not found:
            where = "" if perspective is None else f" from {perspective}"
            raise AteError(
                f"the {self.perspective} model has no trajectory{where} to {task!r} "
                f"(tasks: {', '.join(self.tasks)})"
            )
        froms = ", ".join(self.trajectories[i].perspective for i in found)
        raise AteError(f"{task!r} is reached from {froms}: name the perspective")


def model_name(layout: str, variant: str, perspective: str, tasks: Sequence[str] | None) -> str:
    """The name of a model: layout, variant, perspective (or `FULL`) and, for S, its tasks:
    `sample-D-H`, `7x7-S-A-BCD`, `7x7-D-full`, `7x7-S-full-ABC`."""
    tail = f"-{''.join(tasks)}" if tasks else ""
    return f"{layout}-{variant}-{perspective}{tail}"


def trajectory_name(trajectory: Trajectory, index: int, full: bool) -> str:
    """How state names call a trajectory: ``t{i}_{X}`` (i = index + 1) in the model of one
    perspective, ``t{P}_{X}`` in a full model."""
    return f"t{trajectory.perspective if full else index + 1}_{trajectory.task}"


def location_label(move: Move, cell: Cell) -> str:
    """The name of the observation (move, cell): ``left_r2c1`` (row 2, column 1)."""
    return f"{move.label}_r{cell[0]}c{cell[1]}"


def arrival_cell(trajectory: Trajectory, k: int) -> Cell:
    """Where the person stands after the k-th move of ``trajectory`` (k = 0: before any)."""
    return trajectory.cells[k] if k < len(trajectory) else trajectory.cells[-1]


@dataclass(frozen=True)
class RobustAteModel(AteModel):
    """An ATE-POMDP of weighted paths, pauses and a noisy sensor (`build.robust_ate_model`).

    Its non-terminal states are the nodes of the tasks' path trees, prefixes of equal
    future merged (so every shortest path is its own trajectory, held in far fewer
    states), and with pauses a paused twin of each node that emits ``stay``. Each node
    has its task, its depth (moves done) and its prior weight (the probability of its
    prefix given its task; twins 0). ``trajectories`` holds one path per task, the
    longest (it sets the horizon).
    """

    node_task: tuple[str, ...] = ()
    node_depth: tuple[int, ...] = ()
    node_weight: tuple[float, ...] = ()
    pause: float = 0.0  # the probability that the person stands still in a step
    noise: float = 0.0  # the probability that the robot sees a wrong move

    def weighted_states(
        self, k: int | None, tasks: Iterable[str], perspectives: Iterable[str]
    ) -> dict[int, float]:
        """The states a start belief may hold with their prior weights: the nodes ``k``
        moves deep (k None: every node) of ``tasks``, if the model's perspective is
        among ``perspectives``."""
        wanted = set(tasks)
        if self.perspective not in set(perspectives):
            return {}
        return {
            s: w
            for s, (task, depth, w) in enumerate(
                zip(self.node_task, self.node_depth, self.node_weight, strict=True)
            )
            if task in wanted and w > 0 and (k is None or depth == k)
        }

    def states_of(self, task: str) -> list[int]:
        """Every node of ``task`` (its paused twins too)."""
        return [s for s, t in enumerate(self.node_task) if t == task]

    def task_mass(self, b: np.ndarray) -> dict[str, float]:
        """The belief ``b`` holds on each task's nodes."""
        mass = dict.fromkeys(self.tasks, 0.0)
        for s, task in enumerate(self.node_task):
            mass[task] += float(b[s])
        return mass

    def state_of(self, state: int) -> tuple[str, str, int] | None:
        """(perspective, task, depth) of a node, or None for terminal."""
        if state >= len(self.node_task):
            return None
        return self.perspective, self.node_task[state], self.node_depth[state]
