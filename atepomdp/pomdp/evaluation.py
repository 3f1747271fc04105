"""How good is a policy: its mean discounted return by simulation, and exactly for a controller.

``evaluate(pomdp, policy, episodes=1000, seed=0)`` runs Algorithm 5 (``stepthrough``)
``episodes`` times and returns an `Evaluation`: the mean discounted return Σ γ^(t-1) r_t,
its standard error and 95% interval (normal approximation), and one row per episode. The
policy can be an alpha-vector policy or any object with ``action(b)`` (it acts on the
tracked belief), a `PolicyGraph` or `PolicyTree` controller (it follows its nodes from
``start_node(b0)``; the belief is tracked but not used), or a solver's `Solution` (its
controller when it has one, else its value function). Episode i draws from its own
generator, seeded by ``SeedSequence(seed, spawn_key=(i,))``, so a seed fixes every
episode and ``jobs`` processes give the same frame as one.

``evaluate_exact`` is the value a controller earns, without sampling: the linear system
V(n, s) = R(s, a_n) + γ Σ_s' T(s'|s, a_n) Σ_z O(z|s', a_n) V(next(n, z), s') for a
policy graph followed forever, backward recursion over the layers of a policy tree or
over a graph followed for a finite horizon. ``regret`` compares two policies at a belief.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np
import pandas as pd

from atepomdp._lifetime import worker_pool
from atepomdp.errors import EvaluationError
from atepomdp.pomdp.policy import IMPOSSIBLE, PolicyGraph, PolicyGraphFile, PolicyTree, TreeNode
from atepomdp.pomdp.protocols import Updater
from atepomdp.pomdp.stepthrough import Step, stepthrough, terminal_states

#: The two-sided 95% quantile of the standard normal distribution.
Z_95 = 1.959963984540054

#: Without a horizon, episodes stop once the discounted rest can change the return by less.
HORIZON_TOLERANCE = 1e-6

#: The episode cap of an undiscounted model (its episodes end at its terminal states).
UNDISCOUNTED_STEPS = 1000

#: An observation marked impossible at a node may carry at most this probability.
IMPOSSIBLE_MASS = 1e-9

#: Controllers with at most this many (node, state) pairs are evaluated by a direct solve.
DIRECT_SOLVE_LIMIT = 3000

#: Sweeps of value iteration before a large controller's values are given up.
MAX_SWEEPS = 100_000

#: Columns of `Evaluation.returns`, one row per episode.
RETURN_COLUMNS = ("episode", "return", "total_reward", "steps", "terminated")


@dataclass(frozen=True)
class Evaluation:
    """The result of `evaluate`: per-episode returns and their summary statistics."""

    returns: pd.DataFrame  # RETURN_COLUMNS, one row per episode in episode order
    discount: float
    horizon: int
    seed: int

    @property
    def episodes(self) -> int:
        """The number of episodes run."""
        return len(self.returns)

    @property
    def mean(self) -> float:
        """The mean discounted return."""
        return float(self.returns["return"].mean())

    @property
    def stderr(self) -> float:
        """The standard error of the mean (sample standard deviation / √n; 0 for n = 1)."""
        n = self.episodes
        if n < 2:
            return 0.0
        return float(self.returns["return"].std(ddof=1) / math.sqrt(n))

    @property
    def low(self) -> float:
        """The lower end of the 95% interval of the mean (normal approximation)."""
        return self.mean - Z_95 * self.stderr

    @property
    def high(self) -> float:
        """The upper end of the 95% interval of the mean (normal approximation)."""
        return self.mean + Z_95 * self.stderr

    def __repr__(self) -> str:
        """The summary in one line."""
        return (
            f"Evaluation(mean={self.mean:.6g}, 95% [{self.low:.6g}, {self.high:.6g}], "
            f"{self.episodes} episodes, horizon {self.horizon}, seed {self.seed})"
        )


def is_controller(policy: Any) -> bool:
    """Whether a policy is followed node by node (`PolicyGraph`, `PolicyTree` and alike)."""
    return all(hasattr(policy, verb) for verb in ("start_node", "action", "next"))


def _chosen_policy(policy: Any) -> Any:
    """The policy to run: a solver's Solution stands for its controller when it has one,
    else for its value function; anything else stands for itself."""
    if not hasattr(policy, "action") and hasattr(policy, "graph") and hasattr(policy, "policy"):
        return policy.graph if policy.graph is not None else policy.policy
    if not hasattr(policy, "action"):
        raise EvaluationError(
            f"{type(policy).__name__} is not a policy: it needs action(b), or "
            "start_node/action/next for a controller"
        )
    return policy


def default_horizon(pomdp: Any, tolerance: float = HORIZON_TOLERANCE) -> int:
    """The number of steps after which the rest of any episode changes its discounted
    return by less than ``tolerance``: γ^H · max|R| / (1 − γ) < tolerance. Undiscounted
    models (γ = 1) need terminal states, where episodes end; they get `UNDISCOUNTED_STEPS`."""
    gamma = float(pomdp.discount)
    if gamma >= 1.0:
        if not terminal_states(pomdp):
            raise EvaluationError(
                "the model's discount is 1 and it has no terminal state: give a horizon "
                "(episodes would never end)"
            )
        return UNDISCOUNTED_STEPS
    biggest = float(np.max(np.abs(pomdp.R))) if np.size(pomdp.R) else 0.0
    if biggest == 0.0 or gamma == 0.0:
        return 1
    bound = tolerance * (1.0 - gamma) / biggest
    return max(1, math.ceil(math.log(bound) / math.log(gamma)))


def _horizon(pomdp: Any, policy: Any, horizon: int | None) -> int:
    """The episode length: the given one, a tree's own, or `default_horizon`."""
    tree_horizon = policy.horizon if isinstance(policy, PolicyTree) else None
    if horizon is None:
        return tree_horizon if tree_horizon is not None else default_horizon(pomdp)
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
        raise EvaluationError(f"horizon must be a positive integer, got {horizon!r}")
    if tree_horizon is not None and horizon > tree_horizon:
        raise EvaluationError(
            f"horizon {horizon} is longer than the policy tree's {tree_horizon} steps"
        )
    return int(horizon)


def start_belief(pomdp: Any, b0: np.ndarray | None) -> np.ndarray:
    """b0 as a checked distribution over the model's states (default: its start belief)."""
    b = np.array(pomdp.start if b0 is None else b0, dtype=float)
    if b.shape != (len(pomdp.states),) or np.any(b < 0) or not np.isclose(b.sum(), 1.0):
        raise EvaluationError(f"b0 must be a distribution over the {len(pomdp.states)} states")
    return b


class _NodeFollower:
    """A controller seen as stepthrough's policy: it acts at its current node and moves on
    when told the observation."""

    def __init__(self, controller: Any, b0: np.ndarray) -> None:
        self.controller = controller
        self.node = controller.start_node(b0)

    def action(self, b: np.ndarray) -> int:
        """The current node's action (the belief is not used)."""
        return int(self.controller.action(self.node))

    def observe(self, z: int) -> None:
        """Follow the edge of observation z."""
        self.node = self.controller.next(self.node, z)


def run_controller(
    pomdp: Any,
    controller: Any,
    b0: np.ndarray | None = None,
    *,
    rng: np.random.Generator,
    max_steps: int,
    terminal: Sequence[int] | None = None,
    updater: Updater | None = None,
) -> Iterator[tuple[Any, Step]]:
    """Algorithm 5 with a controller: yield (node, step) per step, the node being the one
    that chose the step's action; the belief is tracked alongside (``step.b``)."""
    b = start_belief(pomdp, b0)
    follower = _NodeFollower(controller, b)
    steps = stepthrough(
        pomdp, follower, b, rng=rng, max_steps=max_steps, terminal=terminal, updater=updater
    )
    for step in steps:
        node = follower.node
        yield node, step
        if step.t < max_steps:
            follower.observe(step.z)


@dataclass(frozen=True)
class _Task:
    """Everything an episode needs, picklable for the worker processes."""

    pomdp: Any
    policy: Any
    b0: np.ndarray
    horizon: int
    terminal: tuple[int, ...]
    updater: Any
    seed: int


def episode_rng(seed: int, episode: int) -> np.random.Generator:
    """The generator of one episode: the same (seed, episode) gives the same draws
    whichever process runs it."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(episode,)))


class _StepOptions(TypedDict):
    """How an episode is stepped, the same for a controller and a belief policy."""

    rng: np.random.Generator
    max_steps: int
    terminal: Sequence[int]
    updater: Updater | None


def _episode(task: _Task, index: int) -> tuple[int, float, float, int, bool]:
    """Run one episode: (index, discounted return, total reward, steps, terminated)."""
    rng = episode_rng(task.seed, index)
    how = _StepOptions(
        rng=rng, max_steps=task.horizon, terminal=task.terminal, updater=task.updater
    )
    steps: Iterator[Step]
    if is_controller(task.policy):
        followed = run_controller(task.pomdp, task.policy, task.b0, **how)
        steps = (step for _, step in followed)
    else:
        steps = stepthrough(task.pomdp, task.policy, task.b0, **how)
    gamma = float(task.pomdp.discount)
    discounted = total = 0.0
    weight = 1.0
    count = 0
    last_state: int | None = None
    for step in steps:
        discounted += weight * step.r
        total += step.r
        weight *= gamma
        count += 1
        last_state = step.sp
    stops = set(task.terminal)
    terminated = count < task.horizon or (last_state is not None and last_state in stops)
    return index, discounted, total, count, terminated


def _run_chunk(task: _Task, indices: Sequence[int]) -> list[tuple[int, float, float, int, bool]]:
    """Run the episodes of one chunk (a worker process's unit of work)."""
    return [_episode(task, i) for i in indices]


def _chunks(episodes: int, jobs: int) -> list[range]:
    """Contiguous episode ranges, several per job so progress can be shown as they finish."""
    size = max(1, math.ceil(episodes / (jobs * 8)))
    return [range(i, min(episodes, i + size)) for i in range(0, episodes, size)]


def evaluate(
    pomdp: Any,
    policy: Any,
    episodes: int = 1000,
    horizon: int | None = None,
    seed: int = 0,
    jobs: int = 1,
    updater: Updater | None = None,
    *,
    b0: np.ndarray | None = None,
    progress: Callable[[int], None] | None = None,
) -> Evaluation:
    """Simulate ``episodes`` episodes of ``policy`` on ``pomdp`` from ``b0`` (default: the
    model's start belief) and summarise their discounted returns.

    An episode ends at a terminal state (absorbing at reward 0, see ``terminal_states``)
    or after ``horizon`` steps (default: a policy tree's horizon, else `default_horizon`).
    ``updater`` replaces the exact Bayes filter of belief-tracking policies. ``jobs > 1``
    runs the episodes in that many processes (policy and updater must be picklable);
    ``progress(n)`` is called as n more episodes finish.
    """
    policy = _chosen_policy(policy)
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise EvaluationError(f"episodes must be a positive integer, got {episodes!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise EvaluationError(f"jobs must be a positive integer, got {jobs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise EvaluationError(f"seed must be a non-negative integer, got {seed!r}")
    task = _Task(
        pomdp=pomdp,
        policy=policy,
        b0=start_belief(pomdp, b0),
        horizon=_horizon(pomdp, policy, horizon),
        terminal=tuple(terminal_states(pomdp)),
        updater=updater,
        seed=int(seed),
    )
    rows: list[tuple[int, float, float, int, bool]] = []
    if jobs == 1:
        for i in range(int(episodes)):
            rows.append(_episode(task, i))
            if progress is not None:
                progress(1)
    else:
        with worker_pool(int(jobs)) as pool:
            futures = [pool.submit(_run_chunk, task, chunk) for chunk in _chunks(episodes, jobs)]
            for future in futures:
                done = future.result()
                rows.extend(done)
                if progress is not None:
                    progress(len(done))
    frame = pd.DataFrame(rows, columns=list(RETURN_COLUMNS))
    frame = frame.sort_values("episode", kind="stable").reset_index(drop=True)
    return Evaluation(frame, float(pomdp.discount), task.horizon, int(seed))


# ---- exact evaluation of a controller --------------------------------------------------


def _joint(pomdp: Any) -> list[np.ndarray]:
    """Per action a, M[a][s, s', z] = T(s'|s, a) · O(z|s', a)."""
    T = np.asarray(pomdp.T, dtype=float)
    O = np.asarray(pomdp.O, dtype=float)  # noqa: E741
    return [T[a][:, :, None] * O[a][None, :, :] for a in range(T.shape[0])]


def _rows(
    graph: PolicyGraph, below: PolicyGraph, joint: list[np.ndarray], where: str
) -> np.ndarray:
    """The successors of ``graph``'s nodes as row indices of ``below`` (−1 where marked
    impossible); EvaluationError for a successor ``below`` lacks or an impossible mark on
    an observation that can happen."""
    index = {int(node): row for row, node in enumerate(below.nodes)}
    rows = np.full(graph.successors.shape, -1, dtype=int)
    for i, node in enumerate(graph.nodes):
        a = int(graph.node_actions[i])
        for z, successor in enumerate(graph.successors[i]):
            successor = int(successor)
            if successor == IMPOSSIBLE:
                mass = float(joint[a][:, :, z].sum(axis=1).max())
                if mass > IMPOSSIBLE_MASS:
                    raise EvaluationError(
                        f"node {int(node)}{where} marks observation {z} impossible after "
                        f"action {a}, but it has probability {mass:.3g} from some state"
                    )
                continue
            if successor not in index:
                raise EvaluationError(
                    f"node {int(node)}{where} goes to {successor} after observation {z}, "
                    "which is not a node of the controller (a .pg of a run stopped at its "
                    "horizon names the previous epoch's vectors: use its PolicyTree)"
                )
            rows[i, z] = index[successor]
    return rows


def _backup(
    pomdp: Any,
    actions: np.ndarray,
    rows: np.ndarray,
    below: np.ndarray,
    joint: list[np.ndarray],
) -> np.ndarray:
    """One step of the controller's Bellman equation: per node, R(·, a_n) plus γ times the
    expected value of the nodes below reached by each observation (values ``below``)."""
    R = np.asarray(pomdp.R, dtype=float)
    gamma = float(pomdp.discount)
    values: np.ndarray = R[actions].copy()
    for a in np.unique(actions):
        mine = np.flatnonzero(actions == a)
        for z in range(rows.shape[1]):
            targets = rows[mine, z]
            ok = targets >= 0
            if not ok.any():
                continue
            # Σ_s' M[a][s, s', z] · V(next, s'), for every node of action a at once
            values[mine[ok]] += gamma * (below[targets[ok]] @ joint[a][:, :, z].T)
    return values


def _graph_infinite(
    pomdp: Any, actions: np.ndarray, rows: np.ndarray, joint: list[np.ndarray]
) -> np.ndarray:
    """V of a closed graph followed forever: a direct solve for small graphs, else value
    iteration of the controller until it changes by less than the horizon tolerance.
    Terminal states (absorbing at reward 0) are worth 0, which makes an undiscounted model
    solvable when the controller reaches them for sure."""
    gamma = float(pomdp.discount)
    k, n_s = len(actions), np.shape(pomdp.R)[1]
    R = np.asarray(pomdp.R, dtype=float)
    live = np.ones(n_s, dtype=bool)
    live[terminal_states(pomdp)] = False
    if k * n_s <= DIRECT_SOLVE_LIMIT:
        P = np.zeros((k * n_s, k * n_s))
        for i in range(k):
            a = int(actions[i])
            for z in range(rows.shape[1]):
                j = int(rows[i, z])
                if j >= 0:
                    P[i * n_s : (i + 1) * n_s, j * n_s : (j + 1) * n_s] += joint[a][:, :, z]
        keep = np.tile(live, k)
        A = np.eye(int(keep.sum())) - gamma * P[np.ix_(keep, keep)]
        values = np.zeros(k * n_s)
        try:
            values[keep] = np.linalg.solve(A, R[actions].reshape(-1)[keep])
        except np.linalg.LinAlgError:
            raise EvaluationError(
                "the controller's value is not finite: with discount 1 it must reach a "
                "terminal state from every state; give a horizon"
            ) from None
        return values.reshape(k, n_s)
    values = R[actions].copy()
    values[:, ~live] = 0.0
    limit = HORIZON_TOLERANCE * (1.0 - gamma) / gamma if gamma < 1.0 else HORIZON_TOLERANCE
    for _ in range(MAX_SWEEPS):
        updated = _backup(pomdp, actions, rows, values, joint)
        change = float(np.max(np.abs(updated - values)))
        values = updated
        if change < limit:
            return values
    raise EvaluationError(
        f"the controller's values did not settle in {MAX_SWEEPS} sweeps (discount "
        f"{gamma:g}): give a horizon"
    )


def bellman_residual(pomdp: Any, graph: PolicyGraph, vectors: np.ndarray) -> float:
    """The largest change one step of the graph's own Bellman equation makes to ``vectors``
    (a row per node, in the graph's order). About 0 when the graph and its vectors belong
    together: a converged run's `.pg`; large for the `.pg` of a run stopped at its
    horizon, whose successors are the previous epoch's vectors."""
    joint = _joint(pomdp)
    rows = _rows(graph, graph, joint, "")
    values = np.asarray(vectors, dtype=float)
    backed = _backup(pomdp, graph.node_actions, rows, values, joint)
    return float(np.max(np.abs(backed - values)))


def controller_values(
    pomdp: Any, controller: PolicyGraph | PolicyTree, horizon: int | None = None
) -> dict[Any, np.ndarray]:
    """V(n, ·) for every node n of a controller, exactly: node id -> |S| values for a
    `PolicyGraph` (followed forever, or for ``horizon`` steps), `TreeNode` -> values for
    a `PolicyTree` (each node for the steps it has left; ``horizon`` at most the tree's,
    counting from its top layer)."""
    joint = _joint(pomdp)
    if isinstance(controller, PolicyTree):
        steps = _horizon(pomdp, controller, horizon)
        top = controller.horizon
        bottom = top - steps + 1
        out: dict[Any, np.ndarray] = {}
        below = None
        for left in range(bottom, top + 1):
            layer = controller.layers[left - 1]
            if below is None:
                values = np.asarray(pomdp.R, dtype=float)[layer.node_actions].copy()
            else:
                lower = controller.layers[left - 2]
                rows = _rows(layer, lower, joint, f" ({left} steps left)")
                values = _backup(pomdp, layer.node_actions, rows, below, joint)
            for node, v in zip(layer.nodes, values, strict=True):
                out[TreeNode(left, int(node))] = v
            below = values
        return out
    if not isinstance(controller, PolicyGraph):
        raise EvaluationError(
            f"exact evaluation needs a PolicyGraph or PolicyTree, got {type(controller).__name__}"
        )
    rows = _rows(controller, controller, joint, "")
    actions = controller.node_actions
    if horizon is None:
        values = _graph_infinite(pomdp, actions, rows, joint)
    else:
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
            raise EvaluationError(f"horizon must be a positive integer, got {horizon!r}")
        values = np.asarray(pomdp.R, dtype=float)[actions].copy()
        for _ in range(int(horizon) - 1):
            values = _backup(pomdp, actions, rows, values, joint)
    return {int(node): v for node, v in zip(controller.nodes, values, strict=True)}


def evaluate_exact(
    pomdp: Any,
    controller: PolicyGraph | PolicyTree,
    b0: np.ndarray | None = None,
    horizon: int | None = None,
) -> float:
    """The expected discounted return of following ``controller`` from
    ``start_node(b0)``: Σ_s b0(s) V(n0, s) (see `controller_values`)."""
    controller = _chosen_policy(controller)
    b = start_belief(pomdp, b0)
    if isinstance(controller, PolicyGraph):
        closed = _reachable(controller, controller.start_node(b))
        values = controller_values(pomdp, closed, horizon)
    else:
        values = controller_values(pomdp, controller, horizon)
    # a tree followed for fewer steps than its horizon still starts at its top layer
    return float(values[controller.start_node(b)] @ b)


def _reachable(graph: PolicyGraph, start: int) -> PolicyGraph:
    """The sub-graph of the nodes reachable from ``start`` (the rest never matters)."""
    index = {int(node): row for row, node in enumerate(graph.nodes)}
    seen = [int(start)]
    known = {int(start)}
    for node in seen:
        row = index.get(node)
        if row is None:
            continue  # reported by _rows with its reason
        for successor in graph.successors[row]:
            successor = int(successor)
            if successor != IMPOSSIBLE and successor not in known:
                known.add(successor)
                seen.append(successor)
    keep = np.array(sorted(index[n] for n in known if n in index), dtype=int)
    if len(keep) == len(graph.nodes):
        return graph
    rows = PolicyGraphFile(graph.nodes[keep], graph.node_actions[keep], graph.successors[keep])
    return PolicyGraph(rows, None, graph.action_names, graph.observation_names)


def _value_at(policy: Any, b0: np.ndarray, pomdp: Any | None) -> float:
    """A policy's value at b0, as `regret` counts it."""
    if isinstance(policy, (int, float, np.floating, np.integer)) and not isinstance(policy, bool):
        return float(policy)
    if isinstance(policy, Evaluation):
        return policy.mean
    policy = _chosen_policy(policy)
    if is_controller(policy):
        if pomdp is None:
            raise EvaluationError("regret of a controller needs the model: pass pomdp=")
        return evaluate_exact(pomdp, policy, b0)
    if hasattr(policy, "value"):
        return float(policy.value(np.asarray(b0, dtype=float)))
    raise EvaluationError(
        f"{type(policy).__name__} has no value at a belief: evaluate it first "
        "(pass the Evaluation) or give a number"
    )


def regret(policy: Any, benchmark: Any, b0: np.ndarray, pomdp: Any | None = None) -> float:
    """How much less ``policy`` earns than ``benchmark`` from belief b0:
    value(benchmark, b0) − value(policy, b0).

    Each side can be a number, an `Evaluation` (its mean), a controller (evaluated exactly;
    needs ``pomdp``) or an alpha-vector policy (its own value function, i.e. what its
    solver claims; pass ``evaluate(...)`` for what following it earns).
    """
    b = np.asarray(b0, dtype=float)
    return _value_at(benchmark, b, pomdp) - _value_at(policy, b, pomdp)
