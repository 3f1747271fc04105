"""Build ATE-POMDPs from the person's behaviours: the T, O and R arrays and the file's header.

`build_ate_model(behaviours, perspective, variant)` is the dissertation's model of one
perspective, `build_full_ate_model(behaviours, variant, perspectives=None)` the model of
every perspective (or of those given); `ate_model_from_trajectories` builds either from
explicit trajectories (e.g. the dissertation's X, Y, Z). The layout of states, actions,
observations and rewards is described in `atepomdp.ate.model`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from atepomdp import __version__
from atepomdp.ate.model import (
    FULL,
    NONE,
    TERMINAL,
    VARIANTS,
    AteModel,
    AteRewards,
    arrival_cell,
    location_label,
    trajectory_name,
)
from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import AteError
from atepomdp.gridworld import Move
from atepomdp.pomdp.model import TabularPOMDP

_LOCATION_LINE = "observations: (move, cell the person then stands in), e.g. left_r2c1"


def build_ate_model(
    behaviours: Behaviours,
    perspective: str,
    variant: str = "D",
    tasks: Iterable[str] | None = None,
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
    location_observations: bool = False,
) -> AteModel:
    """The dissertation's D or S ATE-POMDP of one perspective.

    Args:
        behaviours: the layout's learned (or stated) trajectories.
        perspective: where the person stands: a start (``H``) or a collected object.
        variant: ``D`` (the robot indicates the person's task) or ``S`` (its own).
        tasks: the tasks the model holds (default: every task from ``perspective``).
        rewards: the reward parameters (default `AteRewards()`).
        preference: the robot's task order for S's choice (rank 0 first; default by name);
            tasks missing from it rank after the listed ones, by name.
        location_observations: observe (move, cell the person then stands in).

    Returns:
        The validated model; its file's start belief is uniform over the k = 0 states.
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
    return ate_model_from_trajectories(
        trajectories,
        perspective,
        variant,
        rewards,
        preference,
        layout=behaviours.layout.name,
        location_observations=location_observations,
    )


def build_full_ate_model(
    behaviours: Behaviours,
    variant: str = "D",
    tasks: Iterable[str] | None = None,
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
    perspectives: Iterable[str] | None = None,
    location_observations: bool = False,
) -> AteModel:
    """The single ATE-POMDP of several perspectives: one task action per task, whatever
    the perspective, so the robot need not be told where the person stands.

    Args:
        behaviours: the layout's learned (or stated) trajectories.
        variant: ``D`` or ``S``.
        tasks: the tasks whose trajectories the model holds (default: all).
        rewards: the reward parameters (default `AteRewards()`).
        preference: the robot's task order for S's choice (as `build_ate_model`).
        perspectives: the perspectives it holds (default: every one of the layout).
        location_observations: observe (move, cell the person then stands in).

    Returns:
        The validated model; its file's start belief covers the k = 0 states from the
        starts among ``perspectives``.
    """
    layout = behaviours.layout
    chosen = list(layout.perspectives()) if perspectives is None else list(perspectives)
    unknown = [p for p in chosen if p not in layout.perspectives()]
    if unknown:
        raise AteError(
            f"layout {layout.name!r} has no perspective {', '.join(unknown)} "
            f"(known: {', '.join(layout.perspectives())})"
        )
    wanted = set(layout.tasks if tasks is None else tasks)
    missing = sorted(wanted - set(layout.tasks))
    if missing:
        raise AteError(
            f"layout {layout.name!r} has no task {', '.join(missing)} "
            f"(tasks: {', '.join(layout.tasks)})"
        )
    ordered = [p for p in layout.perspectives() if p in chosen]
    trajectories = [t for p in ordered for t in behaviours.from_perspective(p) if t.task in wanted]
    return ate_model_from_trajectories(
        trajectories,
        FULL,
        variant,
        rewards,
        preference,
        layout=layout.name,
        location_observations=location_observations,
        starts=[p for p in ordered if layout.is_start(p)],
    )


def ate_model_from_trajectories(
    trajectories: Sequence[Trajectory],
    perspective: str,
    variant: str = "D",
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
    layout: str | None = None,
    location_observations: bool = False,
    starts: Sequence[str] | None = None,
) -> AteModel:
    """The ATE-POMDP of explicit trajectories.

    Args:
        trajectories: one per task from ``perspective``, or with ``perspective`` `FULL`
            at most one per (perspective, task), kept in the order given.
        perspective: the perspective of the dissertation's model, or `FULL`.
        variant: ``D`` or ``S``.
        rewards: the reward parameters (default `AteRewards()`).
        preference: the robot's task order for S's choice (rank 0 first).
        layout: the layout's name, for the header and the manifest.
        location_observations: observe (move, cell the person then stands in).
        starts: a full model's perspectives whose k = 0 states carry the file's start
            belief (default: those that are no trajectory's task).

    Returns:
        The validated model.
    """
    if variant not in VARIANTS:
        raise AteError(f"unknown ATE-POMDP variant {variant!r} (use D or S)")
    rewards = rewards or AteRewards()
    full = perspective == FULL
    if not trajectories:
        raise AteError(
            "no trajectories to build the full model from"
            if full
            else f"no tasks to build the {perspective} model from"
        )
    tasks = sorted({t.task for t in trajectories})
    if full:
        keys = [(t.perspective, t.task) for t in trajectories]
        if len(set(keys)) != len(keys):
            raise AteError("two trajectories for one (perspective, task)")
        if starts is None:
            starts = [
                p for p in dict.fromkeys(t.perspective for t in trajectories) if p not in tasks
            ]
        start_of = [t.perspective in starts for t in trajectories]
        if not any(start_of):
            start_of = [True] * len(trajectories)
    else:
        trajectories = sorted(trajectories, key=lambda t: t.task)
        if len(tasks) != len(trajectories):
            named = ", ".join(t.task for t in trajectories)
            raise AteError(f"two trajectories for one task among {named}")
        starts = [perspective]
        start_of = [True] * len(trajectories)
    order = _preference(tasks, preference)
    names = [trajectory_name(t, i, full) for i, t in enumerate(trajectories)]
    pomdp = _ate_pomdp(
        trajectories, names, tasks, variant, rewards, order, location_observations, start_of
    )
    model = AteModel(
        pomdp=pomdp,
        variant=variant,
        trajectories=tuple(trajectories),
        starts=tuple(starts),
        rewards=rewards,
        preference=tuple(order),
        perspective=perspective,
        layout=layout,
        location_observations=location_observations,
    )
    model.pomdp.header = _header(model)
    model.pomdp.validate()
    return model


def _ate_pomdp(
    trajectories: Sequence[Trajectory],
    names: Sequence[str],
    tasks: Sequence[str],
    variant: str,
    rewards: AteRewards,
    order: Sequence[str],
    location_observations: bool,
    start_of: Sequence[bool],
) -> TabularPOMDP:
    """The T/O/R arrays over trajectories laid out one after another.

    Trajectory j has states ``{names[j]}_{k}``, k = 0..len; its task is one of ``tasks``
    (one task action each, so several trajectories may share one). In S, ``assist_X`` also
    pays ``wrong`` in the states of a trajectory from X (the object the person stands on
    is gone). The start belief is uniform over the k = 0 states of the trajectories marked
    in ``start_of``.
    """
    states: list[str] = []
    emits: list[str] = []  # the observation on arriving in each state
    owner: list[int] = []  # the trajectory (0-based) of each state, -1 for terminal
    for j, t in enumerate(trajectories):
        for k in range(len(t) + 1):
            states.append(f"{names[j]}_{k}")
            if k == 0:
                emits.append(NONE)
            elif location_observations:
                emits.append(location_label(t.moves[k - 1], arrival_cell(t, k)))
            else:
                emits.append(t.moves[k - 1].label)
            owner.append(j)
    states.append(TERMINAL)
    emits.append(NONE)
    owner.append(-1)
    if location_observations:
        pairs = {
            (m, arrival_cell(t, k)) for t in trajectories for k, m in enumerate(t.moves, start=1)
        }
        observations = [location_label(m, c) for m, c in sorted(pairs)] + [NONE]
    else:
        used = {m for t in trajectories for m in t.moves}
        observations = [m.label for m in Move if m in used] + [NONE]
    prefix = "human" if variant == "D" else "assist"
    actions = ["wait", *(f"{prefix}_{task}" for task in tasks)]

    n_s, n_a, n_z = len(states), len(actions), len(observations)
    terminal = n_s - 1
    T = np.zeros((n_a, n_s, n_s))
    for s in range(terminal):
        last = owner[s + 1] != owner[s]
        T[0, s, terminal if last else s + 1] = 1.0
    T[0, terminal, terminal] = 1.0
    T[1:, :, terminal] = 1.0
    O = np.zeros((n_a, n_s, n_z))  # noqa: E741
    z_of = {name: z for z, name in enumerate(observations)}
    O[:, np.arange(n_s), [z_of[e] for e in emits]] = 1.0
    R = np.zeros((n_a, n_s))
    horizon = max(len(t) for t in trajectories) + 2
    wrong = rewards.wrong_for(terminal, horizon)
    for s in range(terminal):
        trajectory = trajectories[owner[s]]
        right: str | None
        if variant == "D":
            right = trajectory.task
        else:
            right = static_choice(order, trajectory.task, trajectory.perspective)
        R[1:, s] = wrong
        if right is not None:
            R[1 + tasks.index(right), s] = rewards.correct
    R[0, :terminal] = rewards.wait
    start = np.zeros(n_s)
    firsts = [s for s in range(terminal) if emits[s] == NONE and start_of[owner[s]]]
    start[firsts] = 1.0 / len(firsts)
    return TabularPOMDP(states, actions, observations, T, O, R, 1.0, start)


def static_choice(preference: Sequence[str], task: str, perspective: str) -> str | None:
    """The task S assists while the person is on ``task`` from ``perspective``: its first
    preference, or its second when the person is on the first (dissertation §4.1.2); a
    perspective among the tasks is a collected object and is passed over as well. None
    when no task is left to assist."""
    return next((x for x in preference if x not in (task, perspective)), None)


def _preference(tasks: list[str], preference: Sequence[str] | None) -> list[str]:
    """The model's tasks in the robot's order: listed ones first, the rest by name."""
    listed = [p for p in (preference or []) if p in tasks]
    return listed + sorted(t for t in tasks if t not in listed)


def _header(model: AteModel) -> list[str]:
    """The comment block of the model's .POMDP file: where it comes from and what it means."""
    full = model.full
    if full:
        where = f"perspectives: {' '.join(model.perspectives)} (starts: {' '.join(model.starts)})"
    else:
        where = f"perspective: {model.perspective}"
    lines = [
        f"{'full ' if full else ''}ATE-POMDP ({model.variant}) written by atepomdp {__version__}",
        f"layout: {model.layout or '-'}",
        where,
        f"variant: {model.variant}",
        f"tasks: {' '.join(model.tasks)}"
        + (" (one task action each, whatever the perspective)" if full else ""),
    ]
    lines += [
        f"trajectory {_header_name(model, i)}: {' '.join(t.labels)}"
        for i, t in enumerate(model.trajectories)
    ]
    lines += _reward_lines(model)
    starts = f" from {' '.join(model.starts)}" if full else ""
    lines += [
        f"discount 1, horizon: {model.horizon} (longest trajectory + 2)",
        f"start: uniform over the k = 0 states{starts}; the online phase sets its own beliefs",
    ]
    if model.location_observations:
        lines.append(_LOCATION_LINE)
    return lines


def _header_name(model: AteModel, index: int) -> str:
    """A trajectory as the header names it: ``t1 A`` (one perspective) or ``tH_A``."""
    t = model.trajectories[index]
    return trajectory_name(t, index, True) if model.full else f"t{index + 1} {t.task}"


def _reward_lines(model: AteModel) -> list[str]:
    """The header's reward parameters: what makes a task action right, and the wrong
    reward that makes acting before certainty never optimal."""
    r = model.rewards
    states = model.terminal
    wrong = r.wrong_for(states, model.horizon)
    if r.wrong is None:
        why = [
            f"wrong {wrong:g} = -{states} states x ({r.correct:g} + horizon {model.horizon} "
            f"x {abs(r.wait):g}): below any run of waits, so a task action comes only once",
            "every state of the belief makes it right, under b_full as under b_partial",
        ]
    else:
        why = [f"wrong {wrong:g} (as given; a b_full policy may act before certainty)"]
    if model.variant == "D":
        return [
            f"rewards: wait {r.wait:g}; human_X {r.correct:g} if X is the person's task, "
            "else wrong; terminal 0",
            *why,
        ]
    also = " (a perspective's collected object counts as taken)" if model.full else ""
    return [
        f"rewards: wait {r.wait:g}; assist_X {r.correct:g} if X is the first preference "
        "and the person is on another task,",
        f"  or X is the second and the person is on the first{also}, else wrong; terminal 0",
        *why,
        f"preference (rank 0 first): {' '.join(model.preference)}",
    ]
