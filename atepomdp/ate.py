"""ATE-POMDP models (SPEC §5, dissertation §3.5): one POMDP per perspective of the person,
built from the trajectories of the tasks the person could be doing.

States: for trajectory i (1-based, tasks in name order) of task X with moves m_1..m_L,
``t{i}_{X}_0`` (the person has not acted yet) and ``t{i}_{X}_{k}`` (after the k-th move),
plus one absorbing ``terminal``: |S| = sum |t_i| + n + 1. Actions: ``wait`` and one per
task, ``human_X`` (D, "the person is doing X") or ``assist_X`` (S, "the robot does X").
``wait`` advances along the trajectory (the last state goes to terminal); a task action
goes to terminal. Arriving in ``t{i}_{X}_{k}`` emits ``m_k``; start states and terminal emit
``none``. Rewards: ``wait`` −1; D ``human_X`` +100 in X's states, −100 elsewhere; S
``assist_X`` +100 + (n − rank X) in the states of other tasks and −100 in X's own (rank 0
= the robot's most preferred task among the model's tasks); everything in terminal 0.
γ = 1, solved with horizon = longest trajectory + 2.

The start belief written into the file is uniform over the k = 0 states (the person is
about to start one of the tasks, each equally likely); the online phase sets its own
beliefs (``b_partial``, ``b_full``, restricted to the tasks still available).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from atepomdp import __version__
from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import AtepomdpError
from atepomdp.gridworld import Move
from atepomdp.model import TabularPOMDP

VARIANTS = ("D", "S")
TERMINAL = "terminal"
NONE = "none"


class AteError(AtepomdpError):
    """An ATE-POMDP that cannot be built (unknown variant, task or perspective)."""


@dataclass(frozen=True)
class AteRewards:
    """Reward parameters: waiting, a correct and a wrong task action, S's preference bonus.

    In S, ``assist_X`` pays ``correct + rank_bonus * (n - rank(X))`` when X is not the
    person's task, so among equally safe tasks the robot takes its most preferred one.
    """

    wait: float = -1.0
    correct: float = 100.0
    wrong: float = -100.0
    rank_bonus: float = 1.0


@dataclass(frozen=True)
class AteModel:
    """An ATE-POMDP with the bookkeeping the online phase needs to use it."""

    WAIT = 0  # the index of the `wait` action

    pomdp: TabularPOMDP
    variant: str
    perspective: str
    trajectories: tuple[Trajectory, ...]  # ordered by task name
    rewards: AteRewards
    preference: tuple[str, ...]  # the robot's task order (rank 0 first), the model's tasks
    layout: str | None = None

    @property
    def tasks(self) -> list[str]:
        """The model's tasks, in name order (trajectory i is ``tasks[i - 1]``)."""
        return [t.task for t in self.trajectories]

    @property
    def terminal(self) -> int:
        """The index of the terminal state (the last state)."""
        return self.pomdp.n_states - 1

    @property
    def horizon(self) -> int:
        """The finite horizon to solve with: the longest trajectory + 2."""
        return max(len(t) for t in self.trajectories) + 2

    def state(self, task: str, k: int) -> int:
        """The state of ``task``'s trajectory after ``k`` of its moves (k = 0: not started)."""
        i = self._trajectory_index(task)
        length = len(self.trajectories[i])
        if not 0 <= k <= length:
            raise AteError(f"trajectory of {task} has states k = 0..{length}, not {k}")
        return sum(len(t) + 1 for t in self.trajectories[:i]) + k

    def action_of(self, task: str) -> int:
        """The index of the task action (``human_X`` / ``assist_X``) for ``task``."""
        return 1 + self._trajectory_index(task)

    def task_of(self, action: int) -> str | None:
        """The task a task action names, or None for ``wait``."""
        if action == self.WAIT:
            return None
        if not 1 <= action <= len(self.trajectories):
            raise AteError(f"no action with index {action}")
        return self.trajectories[action - 1].task

    def state_task(self, state: int) -> tuple[str, int] | None:
        """(task, k) of a trajectory state, or None for terminal."""
        offset = 0
        for t in self.trajectories:
            if state <= offset + len(t):
                return t.task, state - offset
            offset += len(t) + 1
        return None

    def manifest(self) -> dict:
        """What a person (or a later run) needs to read the model's file, JSON-ready."""
        states = []
        for index, name in enumerate(self.pomdp.states):
            where = self.state_task(index)
            entry: dict = {"index": index, "name": name}
            if where is not None:
                task, k = where
                t = self.trajectories[self._trajectory_index(task)]
                entry.update(
                    task=task,
                    k=k,
                    cell=list(t.cells[k]) if k < len(t) else list(t.cells[-1]),
                    observation=self.pomdp.observations[int(np.argmax(self.pomdp.O[0, index]))],
                )
            else:
                entry.update(task=None, k=None, cell=None, observation=NONE)
            states.append(entry)
        return {
            "layout": self.layout,
            "perspective": self.perspective,
            "variant": self.variant,
            "tasks": self.tasks,
            "trajectories": [
                {
                    "index": i,
                    "task": t.task,
                    "moves": t.labels,
                    "cells": [list(c) for c in t.cells],
                    "explicit": bool(getattr(t, "explicit", False)),
                }
                for i, t in enumerate(self.trajectories, start=1)
            ],
            "states": states,
            "terminal": self.terminal,
            "actions": list(self.pomdp.actions),
            "observations": list(self.pomdp.observations),
            "rewards": asdict(self.rewards),
            "preference": list(self.preference),
            "discount": self.pomdp.discount,
            "horizon": self.horizon,
            "start": "uniform over the k = 0 states",
        }

    def _trajectory_index(self, task: str) -> int:
        """0-based position of ``task`` among the model's trajectories."""
        for i, t in enumerate(self.trajectories):
            if t.task == task:
                return i
        raise AteError(
            f"the {self.perspective} model has no task {task!r} (tasks: {', '.join(self.tasks)})"
        )


def build_ate_model(
    behaviours: Behaviours,
    perspective: str,
    variant: str = "D",
    tasks: Iterable[str] | None = None,
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
) -> AteModel:
    """The D or S ATE-POMDP of ``perspective`` over ``tasks`` (default: all from there).

    ``preference`` orders the tasks for S's bonus (rank 0 first; default by name); tasks
    missing from it rank after the listed ones, by name.
    """
    trajectories = behaviours.from_perspective(perspective)
    if tasks is not None:
        wanted = set(tasks)
        known = {t.task for t in trajectories}
        unknown = sorted(wanted - known)
        if unknown:
            raise AteError(
                f"no trajectory from {perspective} to {', '.join(unknown)} "
                f"(tasks from {perspective}: {', '.join(sorted(known))})"
            )
        trajectories = [t for t in trajectories if t.task in wanted]
    layout = getattr(getattr(behaviours, "layout", None), "name", None)
    return ate_model_from_trajectories(
        trajectories, perspective, variant, rewards, preference, layout=layout
    )


def ate_model_from_trajectories(
    trajectories: Sequence[Trajectory],
    perspective: str,
    variant: str = "D",
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
    layout: str | None = None,
) -> AteModel:
    """The ATE-POMDP of explicit trajectories (one per task), e.g. the dissertation's X, Y, Z."""
    if variant not in VARIANTS:
        raise AteError(f"unknown ATE-POMDP variant {variant!r} (use D or S)")
    rewards = rewards or AteRewards()
    trajectories = sorted(trajectories, key=lambda t: t.task)
    if not trajectories:
        raise AteError(f"no tasks to build the {perspective} model from")
    tasks = [t.task for t in trajectories]
    if len(set(tasks)) != len(tasks):
        raise AteError(f"two trajectories for one task among {', '.join(tasks)}")
    order = _preference(tasks, preference)

    states: list[str] = []
    emits: list[str] = []  # the observation on arriving in each state
    owner: list[int] = []  # the trajectory (0-based) of each state, -1 for terminal
    for i, t in enumerate(trajectories):
        for k in range(len(t) + 1):
            states.append(f"t{i + 1}_{t.task}_{k}")
            emits.append(NONE if k == 0 else t.moves[k - 1].label)
            owner.append(i)
    states.append(TERMINAL)
    emits.append(NONE)
    owner.append(-1)
    used = {m for t in trajectories for m in t.moves}
    observations = [m.label for m in Move if m in used] + [NONE]
    prefix = "human" if variant == "D" else "assist"
    actions = ["wait", *(f"{prefix}_{task}" for task in tasks)]

    n_s, n_a, n_z = len(states), len(actions), len(observations)
    terminal = n_s - 1
    T = np.zeros((n_a, n_s, n_s))
    for s in range(terminal):
        last = s + 1 < n_s and owner[s + 1] != owner[s]
        T[0, s, terminal if last else s + 1] = 1.0
    T[0, terminal, terminal] = 1.0
    T[1:, :, terminal] = 1.0
    O = np.zeros((n_a, n_s, n_z))  # noqa: E741
    z_of = {name: z for z, name in enumerate(observations)}
    O[:, np.arange(n_s), [z_of[e] for e in emits]] = 1.0
    R = np.zeros((n_a, n_s))
    n = len(tasks)
    for x, task in enumerate(tasks):
        mine = np.array([o == x for o in owner[:terminal]])
        if variant == "D":
            R[1 + x, :terminal] = np.where(mine, rewards.correct, rewards.wrong)
        else:
            bonus = rewards.correct + rewards.rank_bonus * (n - order.index(task))
            R[1 + x, :terminal] = np.where(mine, rewards.wrong, bonus)
    R[0, :terminal] = rewards.wait
    start = np.zeros(n_s)
    firsts = [s for s in range(terminal) if emits[s] == NONE]
    start[firsts] = 1.0 / len(firsts)

    model = AteModel(
        pomdp=TabularPOMDP(states, actions, observations, T, O, R, 1.0, start),
        variant=variant,
        perspective=perspective,
        trajectories=tuple(trajectories),
        rewards=rewards,
        preference=tuple(order),
        layout=layout,
    )
    model.pomdp.header = _header(model)
    model.pomdp.validate()
    return model


def _preference(tasks: list[str], preference: Sequence[str] | None) -> list[str]:
    """The model's tasks in the robot's order: listed ones first, the rest by name."""
    listed = [p for p in (preference or []) if p in tasks]
    return listed + sorted(t for t in tasks if t not in listed)


def _header(model: AteModel) -> list[str]:
    """The comment block of the model's .POMDP file: where it comes from and what it means."""
    r = model.rewards
    lines = [
        f"ATE-POMDP ({model.variant}) written by atepomdp {__version__}",
        f"layout: {model.layout or '-'}",
        f"perspective: {model.perspective}",
        f"variant: {model.variant}",
        f"tasks: {' '.join(model.tasks)}",
    ]
    lines += [
        f"trajectory t{i} {t.task}: {' '.join(t.labels)}"
        for i, t in enumerate(model.trajectories, start=1)
    ]
    if model.variant == "D":
        lines.append(
            f"rewards: wait {r.wait:g}, human_X {r.correct:g} if X is the person's "
            f"task else {r.wrong:g}, terminal 0"
        )
    else:
        lines.append(
            f"rewards: wait {r.wait:g}, assist_X {r.correct:g} + {r.rank_bonus:g} "
            f"x (n - rank X) if X is not the person's task else {r.wrong:g}, "
            "terminal 0"
        )
        lines.append(f"preference (rank 0 first): {' '.join(model.preference)}")
    lines += [
        f"discount 1, horizon: {model.horizon} (longest trajectory + 2)",
        "start: uniform over the k = 0 states; the online phase sets its own beliefs",
    ]
    return lines
