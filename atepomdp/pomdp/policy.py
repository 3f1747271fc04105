"""Policies: a value function's vectors, the alpha-vector policy and policy-graph controllers.

`AlphaVectors` and `PolicyGraphFile` hold what a solver's `.alpha` and `.pg` say, as
numbers (`atepomdp.formats` reads and writes their text). `AlphaVectorPolicy` answers
POMDPs.jl's questions at a belief: `action(b)`, `value(b)`, `actionvalues(b)`.
`PolicyGraph` is the finite-state controller of a `.pg` file: it starts at the node whose
vector is best at the initial belief and follows observations from there, without any
belief update. `PolicyTree` is the controller of a solve stopped at its horizon, built
from every epoch's `.pg`, with the same interface. Ties are broken the same way
everywhere, deterministically: among the vectors within `tie_tolerance` of the best value,
the lowest action index wins, then the lowest vector index, so float noise of 1e-12 in a
solver's output never flips a decision.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from atepomdp.errors import PolicyError

DEFAULT_TIE_TOLERANCE = 1e-9  # relative to max(1, |V(b)|)
#: single beliefs whose chosen vector a policy remembers (a robot meets the same beliefs
#: episode after episode; with thousands of vectors the product is its costliest step)
CHOSEN_MEMO_SIZE = 4096
IMPOSSIBLE = -1  # the successor of an observation that cannot follow a node's action


@dataclass(frozen=True)
class AlphaVectors:
    """A value function as pomdp-solve writes it: `vectors[k]` belongs to `actions[k]`."""

    actions: np.ndarray  # (K,) int
    vectors: np.ndarray  # (K, S) float

    @property
    def n_states(self) -> int:
        """The number of values of each vector."""
        return int(self.vectors.shape[1])

    def values(self, beliefs: np.ndarray) -> np.ndarray:
        """V(b) = max_k alpha_k . b for one belief (S,) or many (N, S)."""
        values: np.ndarray = (np.atleast_2d(beliefs) @ self.vectors.T).max(axis=1)
        return values


@dataclass(frozen=True)
class PolicyGraphFile:
    """The rows of a `.pg` file: node ids, their actions, the successor per observation."""

    nodes: np.ndarray  # (K,) int
    actions: np.ndarray  # (K,) int
    successors: np.ndarray  # (K, Z) int, IMPOSSIBLE where the file says `-` or `X`


class AlphaVectorPolicy:
    """A piecewise-linear convex value function V(b) = max_k alpha_k . b and its greedy policy.

    `vectors[k]` is a vector of |S| values belonging to action `actions[k]` (an index into
    `action_names`).
    """

    def __init__(
        self,
        vectors: np.ndarray,
        actions: Sequence[int] | np.ndarray,
        action_names: Sequence[str],
        tie_tolerance: float = DEFAULT_TIE_TOLERANCE,
    ) -> None:
        vectors = np.array(vectors, dtype=float, ndmin=2)
        actions = np.array(actions, dtype=int).reshape(-1)
        if vectors.shape[0] == 0:
            raise PolicyError("a policy needs at least one alpha vector")
        if actions.shape[0] != vectors.shape[0]:
            raise PolicyError(f"{vectors.shape[0]} vectors but {actions.shape[0]} action indices")
        names = list(action_names)
        bad = actions[(actions < 0) | (actions >= len(names))]
        if bad.size:
            raise PolicyError(
                f"vector action {int(bad[0])} is not one of the {len(names)} actions {names}"
            )
        vectors.setflags(write=False)
        actions.setflags(write=False)
        self.vectors = vectors
        self.actions = actions
        self.action_names = names
        self.tie_tolerance = float(tie_tolerance)
        # vector indices sorted by (action, vector index): the tie-breaking order
        self._order = np.lexsort((np.arange(len(actions)), actions))
        # (tolerance, belief bytes) -> the vector chosen there: the vectors never change
        self._chosen: dict[tuple[float, bytes], int] = {}

    @classmethod
    def from_alpha(
        cls,
        alpha: AlphaVectors,
        action_names: Sequence[str] | None = None,
        tie_tolerance: float = DEFAULT_TIE_TOLERANCE,
    ) -> AlphaVectorPolicy:
        """The policy of a `.alpha` file; without names, actions are called `a0`, `a1`, …."""
        if action_names is None:
            action_names = [f"a{i}" for i in range(int(alpha.actions.max()) + 1)]
        return cls(alpha.vectors, alpha.actions, action_names, tie_tolerance)

    def to_alpha(self) -> AlphaVectors:
        """The vectors as an `AlphaVectors` (for `write_alpha`)."""
        return AlphaVectors(self.actions.copy(), self.vectors.copy())

    @property
    def n_states(self) -> int:
        """The number of states every belief must have."""
        return int(self.vectors.shape[1])

    def __len__(self) -> int:
        """The number of alpha vectors."""
        return int(self.vectors.shape[0])

    def __repr__(self) -> str:
        """Sizes only: a policy can hold thousands of vectors."""
        return (
            f"AlphaVectorPolicy({len(self)} vectors, {self.n_states} states, "
            f"{len(self.action_names)} actions)"
        )

    def _beliefs(self, b: np.ndarray) -> np.ndarray:
        """Beliefs as an (N, S) array, checked against the number of states."""
        beliefs = np.asarray(b, dtype=float)
        if beliefs.ndim not in (1, 2) or beliefs.shape[-1] != self.n_states:
            raise PolicyError(
                f"belief has shape {beliefs.shape}; this policy has {self.n_states} states"
            )
        return np.atleast_2d(beliefs)

    def value(self, b: np.ndarray) -> float | np.ndarray:
        """V(b): a float for one belief (S,), an array for beliefs (N, S)."""
        values = (self._beliefs(b) @ self.vectors.T).max(axis=1)
        return float(values[0]) if np.ndim(b) == 1 else values

    def best_vector(self, b: np.ndarray) -> int | np.ndarray:
        """The index of the vector chosen at b (ties: lowest action, then lowest index);
        remembered per single belief, so a belief met again costs a lookup."""
        beliefs = self._beliefs(b)
        if np.ndim(b) != 1:
            return self._choose(beliefs)
        key = (self.tie_tolerance, beliefs.tobytes())
        found = self._chosen.get(key)
        if found is None:
            found = int(self._choose(beliefs)[0])
            if len(self._chosen) >= CHOSEN_MEMO_SIZE:
                self._chosen.clear()
            self._chosen[key] = found
        return found

    def _choose(self, beliefs: np.ndarray) -> np.ndarray:
        """The chosen vector's index at each belief of an (N, S) array."""
        scores = beliefs @ self.vectors.T  # (N, K)
        best = scores.max(axis=1, keepdims=True)
        tied = scores >= best - self.tie_tolerance * np.maximum(1.0, np.abs(best))
        first = np.argmax(tied[:, self._order], axis=1)  # first tied in tie-breaking order
        chosen: np.ndarray = self._order[first]
        return chosen

    def action(self, b: np.ndarray) -> int | np.ndarray:
        """The greedy action index at b (an array for beliefs (N, S))."""
        chosen = self.best_vector(b)
        return int(self.actions[chosen]) if np.ndim(b) == 1 else self.actions[chosen]

    def action_name(self, b: np.ndarray) -> str:
        """The name of the greedy action at one belief."""
        return self.action_names[int(self.action(np.asarray(b, dtype=float).reshape(-1)))]

    def actionvalues(self, b: np.ndarray) -> np.ndarray:
        """Per action, the best value of its vectors at b; -inf for an action with none.

        Shape (A,) for one belief, (N, A) for beliefs (N, S).
        """
        scores = self._beliefs(b) @ self.vectors.T
        out = np.full((scores.shape[0], len(self.action_names)), -np.inf)
        for a in np.unique(self.actions):
            out[:, a] = scores[:, self.actions == a].max(axis=1)
        return out[0] if np.ndim(b) == 1 else out


class PolicyGraph:
    """The controller of a `.pg` file: node -> action, (node, observation) -> next node.

    pomdp-solve writes, per vector of its final list, the row of the *previous* epoch's list
    reached after each observation. For a converged run the two lists are the same and the
    file is a graph over itself; for a run stopped at a horizon, successors name rows of the
    previous epoch, so such a run's controller is a `PolicyTree` (the solver bridge builds
    one from every epoch's `.pg`).
    """

    def __init__(
        self,
        graph: PolicyGraphFile,
        alpha: AlphaVectors | None = None,
        action_names: Sequence[str] | None = None,
        observation_names: Sequence[str] | None = None,
        tie_tolerance: float = DEFAULT_TIE_TOLERANCE,
    ) -> None:
        self.nodes = np.array(graph.nodes, dtype=int)
        self.node_actions = np.array(graph.actions, dtype=int)
        self.successors = np.array(graph.successors, dtype=int)
        self._row = {int(node): row for row, node in enumerate(self.nodes)}
        if len(self._row) != len(self.nodes):
            raise PolicyError("the policy graph names a node twice")
        n_actions = int(self.node_actions.max()) + 1
        self.action_names = (
            list(action_names) if action_names is not None else [f"a{i}" for i in range(n_actions)]
        )
        self.observation_names = (
            list(observation_names)
            if observation_names is not None
            else [f"o{i}" for i in range(self.successors.shape[1])]
        )
        if len(self.observation_names) != self.successors.shape[1]:
            raise PolicyError(
                f"the policy graph has {self.successors.shape[1]} observations, "
                f"{len(self.observation_names)} names were given"
            )
        self._policy: AlphaVectorPolicy | None = None
        if alpha is not None:
            if len(alpha.actions) != len(self.nodes):
                raise PolicyError(
                    f"the policy graph has {len(self.nodes)} nodes but the "
                    f"value function {len(alpha.actions)} vectors"
                )
            if not np.array_equal(alpha.actions, self.node_actions):
                raise PolicyError("the policy graph's actions differ from the vectors' actions")
            self._policy = AlphaVectorPolicy(
                alpha.vectors, alpha.actions, self.action_names, tie_tolerance
            )

    def __len__(self) -> int:
        """The number of controller nodes."""
        return len(self.nodes)

    def __repr__(self) -> str:
        """Sizes only."""
        return f"PolicyGraph({len(self)} nodes, {self.successors.shape[1]} observations)"

    def _check_node(self, node: int) -> int:
        """The row of a node id, or a PolicyError naming it."""
        row = self._row.get(int(node))
        if row is None:
            raise PolicyError(f"node {node} is not in this policy graph ({len(self)} nodes)")
        return row

    def action(self, node: int) -> int:
        """The action index the controller takes at a node."""
        return int(self.node_actions[self._check_node(node)])

    def next(self, node: int, z: int) -> int:
        """The node after observing z at node; raises PolicyError for an impossible z."""
        row = self._check_node(node)
        if not 0 <= int(z) < self.successors.shape[1]:
            raise PolicyError(f"observation {z} out of range (0..{self.successors.shape[1] - 1})")
        successor = int(self.successors[row, int(z)])
        action = self.action_names[int(self.node_actions[row])]
        if successor == IMPOSSIBLE:
            raise PolicyError(
                f"observation {self.observation_names[int(z)]!r} cannot follow "
                f"action {action!r} at node {node} (marked impossible)"
            )
        if successor not in self._row:
            raise PolicyError(
                f"node {node}'s successor after {self.observation_names[int(z)]!r} is {successor}, "
                "not a node of this graph (a .pg from a run stopped before convergence names "
                "the previous epoch's vectors)"
            )
        return successor

    def start_node(self, b: np.ndarray) -> int:
        """The node whose vector is best at the initial belief b (needs the alpha vectors)."""
        if self._policy is None:
            raise PolicyError("start_node needs the value function: build the graph with alpha")
        return int(
            self.nodes[int(self._policy.best_vector(np.asarray(b, dtype=float).reshape(-1)))]
        )


class TreeNode(NamedTuple):
    """A node of a `PolicyTree`: the row of the value function with `steps_left` to go."""

    steps_left: int
    row: int


class PolicyTree:
    """The controller of a finite-horizon solve that stopped at its horizon: one layer of
    nodes per epoch, because each epoch's `.pg` names rows of the epoch before it.

    `layers[k]` is epoch k+1's `.pg` (so `layers[-1]` is the final epoch's); a node with
    `steps_left = h` is a row of epoch h's list. The interface is `PolicyGraph`'s:
    `start_node(b)`, `action(node)`, `next(node, z)`; after the last step there is no next.
    """

    def __init__(
        self,
        layers: Sequence[PolicyGraphFile],
        alpha: AlphaVectors,
        action_names: Sequence[str] | None = None,
        observation_names: Sequence[str] | None = None,
        tie_tolerance: float = DEFAULT_TIE_TOLERANCE,
    ) -> None:
        if not layers:
            raise PolicyError("a policy tree needs at least one epoch's policy graph")
        final = layers[-1]
        self.layers = [
            PolicyGraph(layer, None, action_names, observation_names) for layer in layers
        ]
        if len(alpha.actions) != len(final.nodes) or not np.array_equal(
            alpha.actions, final.actions
        ):
            raise PolicyError(
                "the final epoch's policy graph does not match the value function "
                f"({len(final.nodes)} nodes, {len(alpha.actions)} vectors)"
            )
        self.action_names = self.layers[-1].action_names
        self.observation_names = self.layers[-1].observation_names
        widths = {layer.successors.shape[1] for layer in self.layers}
        if len(widths) != 1:
            raise PolicyError("the epochs' policy graphs have different numbers of observations")
        self._policy = AlphaVectorPolicy(
            alpha.vectors, alpha.actions, self.action_names, tie_tolerance
        )

    @property
    def horizon(self) -> int:
        """The number of steps the tree plans for."""
        return len(self.layers)

    def __len__(self) -> int:
        """The number of nodes over every epoch."""
        return sum(len(layer) for layer in self.layers)

    def __repr__(self) -> str:
        """Sizes only."""
        return f"PolicyTree(horizon {self.horizon}, {len(self)} nodes)"

    def _layer(self, node: TreeNode) -> PolicyGraph:
        """The epoch a node lives in, or a PolicyError naming the node."""
        steps_left = int(node[0])
        if not 1 <= steps_left <= self.horizon:
            raise PolicyError(
                f"node {tuple(node)} has {steps_left} steps left; this tree plans "
                f"for 1..{self.horizon}"
            )
        return self.layers[steps_left - 1]

    def action(self, node: TreeNode) -> int:
        """The action index the controller takes at a node."""
        return self._layer(node).action(int(node[1]))

    def next(self, node: TreeNode, z: int) -> TreeNode:
        """The node after observing z, one step closer to the horizon; PolicyError for an
        impossible z or when the node's step was the last one."""
        steps_left = int(node[0])
        layer = self._layer(node)
        if steps_left == 1:
            layer._check_node(int(node[1]))
            raise PolicyError(f"node {tuple(node)} is the last step of the horizon: no next node")
        row = layer._check_node(int(node[1]))
        if not 0 <= int(z) < layer.successors.shape[1]:
            raise PolicyError(f"observation {z} out of range (0..{layer.successors.shape[1] - 1})")
        successor = int(layer.successors[row, int(z)])
        if successor == IMPOSSIBLE:
            raise PolicyError(
                f"observation {self.observation_names[int(z)]!r} cannot follow action "
                f"{self.action_names[int(layer.node_actions[row])]!r} at node {tuple(node)} "
                "(marked impossible)"
            )
        below = self.layers[steps_left - 2]
        below._check_node(successor)
        return TreeNode(steps_left - 1, successor)

    def start_node(self, b: np.ndarray) -> TreeNode:
        """The final epoch's node whose vector is best at the initial belief b."""
        best = int(self._policy.best_vector(np.asarray(b, dtype=float).reshape(-1)))
        return TreeNode(self.horizon, int(self.layers[-1].nodes[best]))
