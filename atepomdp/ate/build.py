"""Build ATE-POMDPs from the person's behaviours: the T, O and R arrays and the file's header.

`build_ate_model(behaviours, perspective, variant)` is the dissertation's model of one
perspective, `build_full_ate_model(behaviours, variant, perspectives=None)` the model of
every perspective (or of those given); `ate_model_from_trajectories` builds either from
explicit trajectories (e.g. the dissertation's X, Y, Z). The layout of states, actions,
observations and rewards is described in `atepomdp.ate.model`. `robust_ate_model` builds
the model of one perspective from any paths with their probabilities, pauses and a
noisy sensor (`RobustAteModel`): with one path per task and neither pauses nor noise it
is the dissertation's model, array for array.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from atepomdp import __version__
from atepomdp.ate.model import (
    FULL,
    NONE,
    TERMINAL,
    VARIANTS,
    AteModel,
    AteRewards,
    RobustAteModel,
    arrival_cell,
    location_label,
    trajectory_name,
)
from atepomdp.behaviours import Behaviours, Trajectory, walk_cells
from atepomdp.errors import AteError
from atepomdp.gridworld import Move
from atepomdp.layouts import Layout
from atepomdp.pomdp.model import TabularPOMDP

#: the observation of a step in which the person stood still (a pause)
STAY = "stay"
#: Paths of moves (or their labels) and their probabilities, per (perspective, task):
#: what a person does
PathDistribution = Mapping[tuple[str, str], Sequence[tuple[Sequence[Move | str], float]]]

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


def robust_ate_model(
    layout: Layout,
    paths: PathDistribution,
    perspective: str,
    variant: str = "D",
    *,
    tasks: Iterable[str] | None = None,
    pause: float = 0.0,
    noise: float = 0.0,
    rewards: AteRewards | None = None,
    preference: Sequence[str] | None = None,
) -> RobustAteModel:
    """The ATE-POMDP of one perspective for a person who walks any of several paths.

    Every path of a task is its own trajectory with its probability, and the robot holds
    one belief over them: the paths of a task form a tree of prefixes, and prefixes whose
    futures are equal (the same moves with the same probabilities) are merged into one
    state, which changes no belief over tasks. Under ``wait`` a node moves to a child with
    (1 - pause) x the child's share of its probability, or with ``pause`` to its paused
    twin (which emits ``stay`` and moves on as the node does); a collected node goes to
    terminal. With ``noise`` the robot sees each move as emitted with 1 - noise and as any
    other of the five moves with noise / 4. Rewards as the dissertation's model; a wrong
    task action costs max(N, tasks / smallest path probability) x (correct + horizon x
    |wait|): a state of a belief holds at least that probability over the tasks (the
    moves seen fix the prefix), so the action is never optimal before certainty. With noise
    the robot is never certain: unless ``rewards`` are given, it wagers (±100).

    Args:
        layout: the gridworld (its cells and name).
        paths: per (perspective, task), (moves ending with ``collect``, probability)
            pairs whose probabilities sum to 1, the moves as `Move` or as their labels
            (a recorded distribution as it is read); the keys of other perspectives are
            ignored, so one distribution serves every perspective.
        perspective: where the person stands: a start or a collected object.
        variant: ``D`` or ``S``.
        tasks: the tasks the model holds (default: every task with paths from it).
        pause: the probability that the person stands still in a step of its task.
        noise: the probability that the robot sees a wrong move.
        rewards: the reward parameters (default: see above).
        preference: the robot's task order for S's choice (as `build_ate_model`).

    Returns:
        The validated model.
    """
    if variant not in VARIANTS:
        raise AteError(f"unknown ATE-POMDP variant {variant!r} (use D or S)")
    for what, value in (("pause", pause), ("noise", noise)):
        if not 0.0 <= value < 1.0:
            raise AteError(f"the {what} probability must be in [0, 1), not {value}")
    known = sorted({t for p, t in paths if p == perspective})
    chosen = known if tasks is None else sorted(set(tasks))
    missing = [t for t in chosen if t not in known]
    if missing or not chosen:
        raise AteError(
            f"no paths from {perspective} to {', '.join(missing) or 'any task'} "
            f"(tasks with paths from {perspective}: {', '.join(known) or 'none'})"
        )
    nodes: list[_Node] = []
    longest: list[Trajectory] = []
    for number, task in enumerate(chosen, start=1):
        pairs = [
            (tuple(m if isinstance(m, Move) else Move.parse(m) for m in moves), float(w))
            for moves, w in paths[(perspective, task)]
        ]
        _check_paths(perspective, task, pairs)
        nodes += _path_nodes(f"t{number}_{task}", task, pairs, len(nodes))
        moves = max((m for m, _ in pairs), key=len)
        cells = walk_cells(layout, layout.cell_of(perspective), moves)
        longest.append(Trajectory(perspective, task, moves, cells))
    main = len(nodes)
    if pause > 0:
        nodes += [
            _Node(n.task, n.depth, 0.0, STAY, n.children, f"{n.name}p")
            for n in nodes[:main]
            if n.children
        ]
    twin = {id(n): main + i for i, n in enumerate(n for n in nodes[:main] if n.children)}
    tasks_ = chosen
    order = _preference(tasks_, preference)
    used = {n.emits for n in nodes if n.emits not in (NONE, STAY)}
    labels = [m.label for m in Move if noise > 0 or m.label in used]
    observations = labels + ([STAY] if pause > 0 else []) + [NONE]
    prefix = "human" if variant == "D" else "assist"
    actions = ["wait", *(f"{prefix}_{task}" for task in tasks_)]
    n_s, n_a, n_z = len(nodes) + 1, len(actions), len(observations)
    terminal = n_s - 1
    T = np.zeros((n_a, n_s, n_s))
    for s, node in enumerate(nodes):
        if not node.children:
            T[0, s, terminal] = 1.0
            continue
        for child, share in node.children:
            T[0, s, child] += (1.0 - pause) * share
        if pause > 0:
            T[0, s, twin[id(nodes[s])] if s < main else s] += pause
    T[0, terminal, terminal] = 1.0
    T[1:, :, terminal] = 1.0
    O = np.zeros((n_a, n_s, n_z))  # noqa: E741
    z_of = {name: z for z, name in enumerate(observations)}
    for s, node in enumerate([*nodes, _Node("", 0, 0.0, NONE, (), TERMINAL)]):
        if noise > 0 and node.emits in labels:
            O[:, s, [z_of[x] for x in labels]] = noise / (len(labels) - 1)
            O[:, s, z_of[node.emits]] = 1.0 - noise
        else:
            O[:, s, z_of[node.emits]] = 1.0
    horizon = max(len(t) for t in longest) + 2
    if rewards is None:
        smallest = min(w for t in chosen for _, w in paths[(perspective, t)])
        scale = max(terminal, math.ceil(len(tasks_) / smallest - 1e-9))
        rewards = AteRewards(wrong=-100.0) if noise > 0 else AteRewards()
        wrong = rewards.wrong_for(scale, horizon)
        if scale != terminal and noise == 0:
            rewards = AteRewards(wrong=wrong)
    else:
        wrong = rewards.wrong_for(terminal, horizon)
    R = np.zeros((n_a, n_s))
    for s, node in enumerate(nodes):
        right = node.task if variant == "D" else static_choice(order, node.task, perspective)
        R[1:, s] = wrong
        if right is not None:
            R[1 + tasks_.index(right), s] = rewards.correct
    R[0, :terminal] = rewards.wait
    start = np.zeros(n_s)
    roots = [s for s, n in enumerate(nodes[:main]) if n.depth == 0]
    start[roots] = 1.0 / len(roots)
    names = [n.name for n in nodes] + [TERMINAL]
    pomdp = TabularPOMDP(names, actions, observations, T, O, R, 1.0, start)
    model = RobustAteModel(
        pomdp=pomdp,
        variant=variant,
        trajectories=tuple(longest),
        starts=(perspective,),
        rewards=rewards,
        preference=tuple(order),
        perspective=perspective,
        layout=layout.name,
        node_task=tuple(n.task for n in nodes),
        node_depth=tuple(n.depth for n in nodes),
        node_weight=tuple(n.weight for n in nodes),
        pause=pause,
        noise=noise,
    )
    pomdp.header = _header(model) + _robust_lines(model, paths, chosen)
    pomdp.validate()
    return model


class _Node:
    """A state of a robust model: a set of merged prefixes of one task's paths."""

    def __init__(
        self,
        task: str,
        depth: int,
        weight: float,
        emits: str,
        children: tuple[tuple[int, float], ...],
        name: str,
    ) -> None:
        self.task, self.depth, self.weight, self.emits = task, depth, weight, emits
        self.children = children  # (state index, share of this node's probability)
        self.name = name


def _check_paths(perspective: str, task: str, pairs: list[tuple[tuple[Move, ...], float]]) -> None:
    """AteError unless every path ends with its only ``collect`` and the probabilities are
    positive and sum to 1."""
    where = f"paths {perspective} -> {task}"
    if not pairs:
        raise AteError(f"{where}: none given")
    for moves, w in pairs:
        if not moves or moves[-1] is not Move.COLLECT or Move.COLLECT in moves[:-1]:
            raise AteError(f"{where}: a path must end with its only collect, not {moves}")
        if not w > 0:
            raise AteError(f"{where}: probabilities must be positive, not {w}")
    total = sum(w for _, w in pairs)
    if abs(total - 1.0) > 1e-9:
        raise AteError(f"{where}: probabilities sum to {total:g}, not 1")


def _path_nodes(
    name: str, task: str, pairs: list[tuple[tuple[Move, ...], float]], offset: int
) -> list[_Node]:
    """The merged prefix tree of one task's paths, its root first, by depth (one path: the
    chain of the dissertation's trajectory, named as it is)."""
    weight: dict[tuple[Move, ...], float] = {}
    kids: dict[tuple[Move, ...], list[tuple[Move, ...]]] = {}
    for moves, w in pairs:
        for k in range(len(moves) + 1):
            prefix = moves[:k]
            if prefix not in weight:
                weight[prefix] = 0.0
                kids[prefix] = []
                if k:
                    kids[moves[: k - 1]].append(prefix)
            weight[prefix] += w
    signature: dict[tuple[Move, ...], int] = {}
    ids: dict[tuple[object, ...], int] = {}
    for prefix in sorted(weight, key=len, reverse=True):  # children before parents
        key = (
            len(prefix),
            prefix[-1].label if prefix else NONE,
            tuple(
                sorted((signature[c], round(weight[c] / weight[prefix], 12)) for c in kids[prefix])
            ),
        )
        signature[prefix] = ids.setdefault(key, len(ids))
    first: dict[int, tuple[Move, ...]] = {}
    mass: dict[int, float] = {}
    for prefix in sorted(weight, key=len):  # by depth, in the order the paths came
        sig = signature[prefix]
        first.setdefault(sig, prefix)
        mass[sig] = mass.get(sig, 0.0) + weight[prefix]
    order = sorted(first, key=lambda sig: len(first[sig]))
    index = {sig: offset + i for i, sig in enumerate(order)}
    per_depth: dict[int, int] = {}
    for sig in order:
        per_depth[len(first[sig])] = per_depth.get(len(first[sig]), 0) + 1
    seen: dict[int, int] = {}
    nodes = []
    for sig in order:
        prefix = first[sig]
        depth = len(prefix)
        shares: dict[int, float] = {}
        for c in kids[prefix]:
            shares[index[signature[c]]] = weight[c] / weight[prefix]
        nth = seen.get(depth, 0)
        seen[depth] = nth + 1
        suffix = f"n{nth}" if per_depth[depth] > 1 else ""
        nodes.append(
            _Node(
                task,
                depth,
                mass[sig],
                prefix[-1].label if prefix else NONE,
                tuple(shares.items()),
                f"{name}_{depth}{suffix}",
            )
        )
    return nodes


def _robust_lines(model: RobustAteModel, paths: PathDistribution, tasks: list[str]) -> list[str]:
    """The header's account of what makes the model robust (nothing for the
    dissertation's)."""
    lines = []
    counts = {t: len(paths[(model.perspective, t)]) for t in tasks}
    if any(c > 1 for c in counts.values()):
        shown = " ".join(f"{t}:{c}" for t, c in counts.items())
        lines.append(f"paths per task (one belief over them, equal futures merged): {shown}")
    if model.pause > 0:
        lines.append(f"pauses: the person stands still with probability {model.pause:g} (stay)")
    if model.noise > 0:
        lines.append(f"noisy sensor: a wrong move is seen with probability {model.noise:g}")
    return lines
