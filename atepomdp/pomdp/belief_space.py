"""Points of a model's belief space: samples to plot or to seed the grid method, and the
beliefs a controller's nodes stand for.

``sample_belief_space(pomdp, n, method)``: ``"random"`` draws n beliefs uniformly from the
simplex (flat Dirichlet); ``"regular"`` is the finest regular grid (coordinates k/r) with
at most n points (at least the |S| corners); ``"trajectories"`` collects the beliefs met
while acting (uniformly random actions, or a given policy) from the start belief, episode
after episode. ``estimate_belief_for_nodes(pomdp, controller)`` gives each node the mean
of the beliefs held while it acts (``"simulate"``), or of the sampled beliefs where its
vector is the best (``"sample"``); a node never met gets NaNs.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from atepomdp.errors import BeliefError
from atepomdp.pomdp.evaluation import default_horizon, run_controller, start_belief
from atepomdp.pomdp.policy import PolicyGraph, PolicyTree, TreeNode
from atepomdp.pomdp.stepthrough import stepthrough, terminal_states

METHODS = ("random", "regular", "trajectories")
NODE_METHODS = ("simulate", "sample")

#: Steps per episode of the "trajectories" method when no horizon is given.
TRAJECTORY_HORIZON = 20


class _RandomActions:
    """A policy that picks every action with the same probability (its own generator)."""

    def __init__(self, n_actions: int, rng: np.random.Generator) -> None:
        self.n_actions = n_actions
        self.rng = rng

    def action(self, b: np.ndarray) -> int:
        """A uniformly random action index."""
        return int(self.rng.integers(self.n_actions))


def regular_grid(n_states: int, resolution: int) -> np.ndarray:
    """Every belief whose coordinates are multiples of 1/resolution, one per row (in
    lexicographic order of the counts, the first state's largest first)."""
    rows: list[list[int]] = []

    def fill(prefix: list[int], left: int, slots: int) -> None:
        if slots == 1:
            rows.append([*prefix, left])
            return
        for k in range(left, -1, -1):
            fill([*prefix, k], left - k, slots - 1)

    fill([], resolution, n_states)
    return np.array(rows, dtype=float) / resolution


def _grid_size(n_states: int, resolution: int) -> int:
    """The number of points of `regular_grid`: C(resolution + |S| − 1, |S| − 1)."""
    return math.comb(resolution + n_states - 1, n_states - 1)


def _trajectory_beliefs(
    pomdp: Any,
    n: int,
    rng: np.random.Generator,
    horizon: int,
    policy: Any | None,
    b0: np.ndarray,
) -> Iterator[np.ndarray]:
    """Beliefs met while acting from b0, episode after episode (b0 first in each)."""
    chooser = policy if policy is not None else _RandomActions(len(pomdp.actions), rng)
    stops = terminal_states(pomdp)
    produced = 0
    while True:
        yield b0
        produced += 1
        for step in stepthrough(pomdp, chooser, b0, rng=rng, max_steps=horizon, terminal=stops):
            if produced >= n:
                return
            yield step.bp
            produced += 1
        if produced >= n:
            return


def sample_belief_space(
    pomdp: Any,
    n: int,
    method: str = "random",
    seed: int = 0,
    *,
    horizon: int | None = None,
    policy: Any | None = None,
    b0: np.ndarray | None = None,
) -> np.ndarray:
    """Beliefs of ``pomdp``, one per row (see the module's doc for the methods).

    ``horizon`` (default 20), ``policy`` and ``b0`` (default: the model's start) steer
    the ``"trajectories"`` method.
    """
    if method not in METHODS:
        raise BeliefError(f"unknown method {method!r} (methods: {', '.join(METHODS)})")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise BeliefError(f"n must be a positive integer, got {n!r}")
    n_states = len(pomdp.states)
    if method == "regular":
        resolution = 1
        while _grid_size(n_states, resolution + 1) <= n:
            resolution += 1
        return regular_grid(n_states, resolution)
    rng = np.random.default_rng(seed)
    if method == "random":
        return rng.dirichlet(np.ones(n_states), size=int(n))
    start = start_belief(pomdp, b0)
    steps = horizon if horizon is not None else TRAJECTORY_HORIZON
    return np.array(list(_trajectory_beliefs(pomdp, int(n), rng, steps, policy, start)))


def belief_trajectories(
    pomdp: Any,
    count: int,
    seed: int = 0,
    *,
    horizon: int = TRAJECTORY_HORIZON,
    policy: Any | None = None,
    b0: np.ndarray | None = None,
) -> list[np.ndarray]:
    """``count`` episodes' beliefs (b0, b1, ...), one (steps + 1, |S|) array each, acting
    with ``policy`` or uniformly random actions."""
    rng = np.random.default_rng(seed)
    start = start_belief(pomdp, b0)
    chooser = policy if policy is not None else _RandomActions(len(pomdp.actions), rng)
    stops = terminal_states(pomdp)
    out = []
    for _ in range(int(count)):
        beliefs = [start]
        for step in stepthrough(pomdp, chooser, start, rng=rng, max_steps=horizon, terminal=stops):
            beliefs.append(step.bp)
        out.append(np.array(beliefs))
    return out


def controller_nodes(controller: PolicyGraph | PolicyTree) -> list[Any]:
    """Every node of a controller: ids of a graph, `TreeNode`s of a tree (top layer first)."""
    if isinstance(controller, PolicyTree):
        return [
            TreeNode(left, int(node))
            for left in range(controller.horizon, 0, -1)
            for node in controller.layers[left - 1].nodes
        ]
    return [int(node) for node in controller.nodes]


def estimate_belief_for_nodes(
    pomdp: Any,
    controller: PolicyGraph | PolicyTree,
    method: str = "simulate",
    *,
    episodes: int = 200,
    horizon: int | None = None,
    n: int = 2000,
    seed: int = 0,
    b0: np.ndarray | None = None,
) -> dict[Any, np.ndarray]:
    """node -> the mean belief behind it (NaNs for a node never met).

    ``"simulate"``: follow the controller from ``start_node(b0)`` for ``episodes``
    episodes of ``horizon`` steps (default: a tree's horizon, else `default_horizon`),
    averaging the belief held at each node. ``"sample"``: n random beliefs, each counted
    for the node whose vector is best there (a `PolicyGraph` with its vectors).
    """
    if method not in NODE_METHODS:
        raise BeliefError(f"unknown method {method!r} (methods: {', '.join(NODE_METHODS)})")
    n_states = len(pomdp.states)
    sums: dict[Any, np.ndarray] = {
        node: np.zeros(n_states) for node in controller_nodes(controller)
    }
    counts: dict[Any, int] = dict.fromkeys(sums, 0)
    if method == "sample":
        if not isinstance(controller, PolicyGraph):
            raise BeliefError("the 'sample' method needs a PolicyGraph with its vectors")
        for b in sample_belief_space(pomdp, n, "random", seed):
            node = controller.start_node(b)
            sums[node] += b
            counts[node] += 1
    else:
        start = start_belief(pomdp, b0)
        if horizon is None:
            steps = controller.horizon if isinstance(controller, PolicyTree) else None
            steps = steps if steps is not None else default_horizon(pomdp)
        else:
            steps = int(horizon)
        stops = terminal_states(pomdp)
        rng = np.random.default_rng(seed)
        for _ in range(int(episodes)):
            for node, step in run_controller(
                pomdp, controller, start, rng=rng, max_steps=steps, terminal=stops
            ):
                sums[node] += step.b
                counts[node] += 1
    return {
        node: (sums[node] / counts[node] if counts[node] else np.full(n_states, np.nan))
        for node in sums
    }
