"""The beliefs an ATE-POMDP is started from (dissertation §4.1), one function each.

``b_partial(model, k)`` is uniform over the states k moves into each trajectory long
enough (the robot counts the person's actions), ``b_full(model)`` uniform over every
non-terminal state of the trajectories. Both take the tasks still ``available`` and the
``perspectives`` the person may stand on (default: the model's own perspective, or for a
full model every perspective the available tasks leave possible: a start or an object
already collected). ``on_the_way`` is the belief that the person is still on given
trajectories, ``runtime_beliefs`` every belief a robot can start a model from (the grid
method's seeds), ``seeds`` b_full and every b_partial(k). A request no state fits is a
`BeliefError`.
"""

from __future__ import annotations

import contextlib
import itertools
from collections.abc import Iterable

import numpy as np

from atepomdp.ate.model import AteModel, RobustAteModel
from atepomdp.errors import BeliefError

#: the two kinds of initial belief: b_partial and b_full
BELIEFS: tuple[str, ...] = ("partial", "full")
#: how the dissertation's tables name them
BELIEF_LABELS: dict[str, str] = {"partial": "b_partial", "full": "b_full"}


def b_partial(
    model: AteModel,
    k: int,
    available: Iterable[str] | None = None,
    perspectives: Iterable[str] | None = None,
) -> np.ndarray:
    """Uniform over the states ``k`` actions into each fitting trajectory.

    Args:
        model: the ATE-POMDP.
        k: how many actions the person has done in its current task (the robot counts
            time steps); a trajectory shorter than ``k`` cannot be the current one.
        available: the tasks still to do (default: all of the model's).
        perspectives: where the person may stand (default: see the module).

    Returns:
        The belief over the model's states.
    """
    if k < 0:
        raise BeliefError(f"k = {k}: the person cannot have done a negative number of actions")
    return _weighted(model, _states(model, k, available, perspectives), f"b_partial with k = {k}")


def b_full(
    model: AteModel,
    available: Iterable[str] | None = None,
    perspectives: Iterable[str] | None = None,
) -> np.ndarray:
    """Uniform over every non-terminal state of the fitting trajectories.

    Args:
        model: the ATE-POMDP.
        available: the tasks still to do (default: all of the model's).
        perspectives: where the person may stand (default: see the module).

    Returns:
        The belief over the model's states.
    """
    return _weighted(model, _states(model, None, available, perspectives), "b_full")


def on_the_way(
    model: AteModel,
    trajectories: Iterable[tuple[str, str]],
    k: int | None,
    starts: dict[tuple[str, str], tuple[int, int]] | None = None,
) -> np.ndarray:
    """Uniform over the states k moves into the (perspective, task) trajectories long
    enough (k None: over all their states): a person known to be still on one of them.
    ``starts``: the model's `_trajectory_starts`, when the caller asks for many."""
    starts = _trajectory_starts(model) if starts is None else starts
    chosen: list[int] = []
    for perspective, task in trajectories:
        if (perspective, task) not in starts:
            model.trajectory(perspective, task)  # the model's error naming what it lacks
        offset, length = starts[(perspective, task)]
        if k is None:
            chosen += range(offset, offset + length + 1)
        elif k <= length:
            chosen.append(offset + k)
    if not chosen:
        raise BeliefError(f"no trajectory of the person's way fits k = {k}")
    return _uniform(model, chosen, "the way")


def seeds(model: AteModel) -> list[np.ndarray]:
    """b_full and every b_partial(k), k = 0..longest trajectory (a study's grid seeds)."""
    longest = max(len(t) for t in model.trajectories)
    return [b_full(model), *(b_partial(model, k) for k in range(longest + 1))]


def runtime_beliefs(model: AteModel) -> np.ndarray:
    """Every initial belief a robot can start ``model`` from, one per row, each once.

    Task sets: any subset of the model's tasks for D (the robot's list; a reset's "every
    task it has not done" is one too), the model's own set for S. Perspective sets: the
    model's own; for a full model each single perspective (the start, or the task it
    inferred), for S also every set of tasks (the support of an uncertain inference), and
    all of them (the widened belief after a reset). For each, b_full and b_partial at
    every k; a full S model also the person still on the trajectories from one
    perspective to any set of tasks (`on_the_way`). A superset of what the robots meet;
    the grid method closes it under belief updates, so it is exact where they use it.
    """
    tasks = list(model.tasks)
    subsets = _subsets(tasks) if model.variant == "D" else [tuple(tasks)]
    wheres: list[tuple[str, ...]] = []
    if model.full:
        wheres += [(p,) for p in model.perspectives]
        if model.variant == "S":
            wheres += [u for u in _subsets(tasks) if len(u) > 1]
    wheres.append(tuple(model.perspectives))
    longest = max(len(t) for t in model.trajectories)
    found = []
    for subset in subsets:
        for where in wheres:
            for k in range(longest + 1):
                with contextlib.suppress(BeliefError):
                    found.append(b_partial(model, k, subset, where))
            with contextlib.suppress(BeliefError):
                found.append(b_full(model, subset, where))
    if model.full and model.variant == "S":  # S still watching the person on its way
        known = {(t.perspective, t.task) for t in model.trajectories}
        starts = _trajectory_starts(model)
        for p in model.perspectives:
            for u in _subsets(tasks):
                way = [(p, x) for x in u if (p, x) in known]
                for k in [*range(longest + 1), None]:
                    with contextlib.suppress(BeliefError):
                        found.append(on_the_way(model, way, k, starts))
    return _distinct(found)


def _states(
    model: AteModel,
    k: int | None,
    available: Iterable[str] | None,
    perspectives: Iterable[str] | None,
) -> dict[int, float]:
    """The weighted states ``k`` moves into the trajectories to an available task from one
    of ``perspectives`` (k None: all their states; tasks the model does not hold simply do
    not count)."""
    tasks = set(model.tasks if available is None else available)
    if perspectives is not None:
        where = set(perspectives)
    elif model.full:
        where = set(model.possible_perspectives(tasks))
    else:
        where = set(model.perspectives)
    if isinstance(model, RobustAteModel):
        return model.weighted_states(k, tasks, where)
    out: dict[int, float] = {}
    offset = 0  # trajectory i's states follow those of the ones before it (`AteModel.state`)
    for t in model.trajectories:
        length = len(t)
        if t.task in tasks and t.perspective in where:
            if k is None:
                out.update((offset + j, 1.0) for j in range(length + 1))
            elif k <= length:
                out[offset + k] = 1.0
        offset += length + 1
    return out


def _trajectory_starts(model: AteModel) -> dict[tuple[str, str], tuple[int, int]]:
    """(perspective, task) -> (the trajectory's first state, its length): its states
    follow those of the trajectories before it (`AteModel.state`)."""
    starts: dict[tuple[str, str], tuple[int, int]] = {}
    offset = 0
    for t in model.trajectories:
        starts.setdefault((t.perspective, t.task), (offset, len(t)))
        offset += len(t) + 1
    return starts


def _weighted(model: AteModel, weights: dict[int, float], what: str) -> np.ndarray:
    """The belief proportional to ``weights``; BeliefError when there are none."""
    if not weights:
        raise BeliefError(f"no state of the {model.perspective} model fits {what}")
    b = np.zeros(model.pomdp.n_states)
    b[list(weights)] = list(weights.values())
    out: np.ndarray = b / b.sum()
    return out


def _uniform(model: AteModel, indices: list[int], what: str) -> np.ndarray:
    """The uniform belief over ``indices``; BeliefError when there are none."""
    if not indices:
        raise BeliefError(f"no state of the {model.perspective} model fits {what}")
    b = np.zeros(model.pomdp.n_states)
    b[indices] = 1.0 / len(indices)
    return b


def _subsets(items: Iterable[str]) -> list[tuple[str, ...]]:
    """Every non-empty subset of ``items`` (in their order)."""
    items = list(items)
    return [c for r in range(1, len(items) + 1) for c in itertools.combinations(items, r)]


def _distinct(beliefs: Iterable[np.ndarray]) -> np.ndarray:
    """The beliefs, each once (equal to 12 decimals) in first-seen order, a row each."""
    rows: dict[bytes, np.ndarray] = {}
    for b in beliefs:
        rows.setdefault(np.round(b, 12).tobytes(), b)
    return np.array(list(rows.values()))
