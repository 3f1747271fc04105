"""The controller of a finite-horizon solve: followed along every observation sequence of
tiger, each action must be greedy for the steps that remain, by brute-force expectimax."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from helpers import Expectimax

from atepomdp.errors import PolicyError
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.policy import PolicyGraph, PolicyTree, TreeNode
from atepomdp.solver.pomdpsolve import PomdpSolve


def observe(model: TabularPOMDP, b: np.ndarray, a: int, z: int) -> tuple[float, np.ndarray]:
    """P(z | b, a) and the belief after it (a zero P gives b back)."""
    joint = (b @ model.T[a]) * model.O[a][:, z]
    p = float(joint.sum())
    return p, (joint / p if p > 0 else b)


def follow_every_sequence(tree: PolicyTree, model: TabularPOMDP, horizon: int) -> int:
    """Walk the tree along every observation sequence from the start belief; at each step
    assert its action is greedy for the steps left. Returns the number of steps checked."""
    truth = Expectimax(model)
    checked = 0
    for observations in itertools.product(range(model.n_observations), repeat=horizon - 1):
        b, node = model.start, tree.start_node(model.start)
        for step in range(horizon):
            steps_left = horizon - step
            assert node.steps_left == steps_left
            q = truth.q_values(b, steps_left)[0]
            a = tree.action(node)
            assert q[a] >= q.max() - 1e-7 * max(1.0, abs(q.max())), (
                f"after {observations[:step]}: {model.actions[a]} is worth {q[a]:.4f}, "
                f"the best {q.max():.4f} ({model.actions[int(q.argmax())]})"
            )
            checked += 1
            if step == horizon - 1:
                with pytest.raises(PolicyError, match="last step"):
                    tree.next(node, 0)
                break
            z = observations[step]
            p, b = observe(model, b, a, z)
            if p == 0:
                break
            node = tree.next(node, z)
    return checked


@pytest.mark.parametrize("horizon", [2, 3, 4, 5])
@pytest.mark.parametrize("discount", [0.75, 0.95])
def test_tiger_tree_is_greedy_for_the_remaining_horizon(
    solver_binary, horizon: int, discount: float
) -> None:
    model = tiger(discount)
    solution = PomdpSolve(horizon=horizon, binary=solver_binary).solve(model)
    assert not solution.converged
    assert isinstance(solution.graph, PolicyTree)
    assert solution.graph.horizon == horizon
    assert follow_every_sequence(solution.graph, model, horizon) >= 2 ** (horizon - 1)


def test_tiger_horizon_4_does_not_open_the_tigers_door(solver_binary) -> None:
    """Hearing the tiger on the left twice from the start: open the right door or listen."""
    model = tiger(0.95)
    tree = PomdpSolve(horizon=4, binary=solver_binary).solve(model).graph
    assert isinstance(tree, PolicyTree)
    left = model.observation_index("tiger-left")
    node = tree.start_node(model.start)
    assert model.actions[tree.action(node)] == "listen"
    node = tree.next(tree.next(node, left), left)
    assert model.actions[tree.action(node)] != "open-left"


def test_converged_run_keeps_its_graph(solver_binary) -> None:
    """Without a horizon tiger converges to a set that is its own successor: a graph."""
    solution = PomdpSolve(binary=solver_binary).solve(tiger(0.75))
    assert solution.converged
    assert isinstance(solution.graph, PolicyGraph)


def test_without_a_controller_there_is_no_graph_to_misread(solver_binary) -> None:
    """controller=False skips every epoch's files; a horizon-stopped run then has no graph
    rather than a final .pg read as if it named its own rows."""
    solution = PomdpSolve(horizon=3, binary=solver_binary, controller=False).solve(tiger())
    assert not solution.converged
    assert solution.graph is None
    assert "-save_all" not in PomdpSolve(horizon=3, controller=False).arguments()


def test_tree_rejects_nodes_outside_it(solver_binary) -> None:
    tree = PomdpSolve(horizon=2, binary=solver_binary).solve(tiger()).graph
    assert isinstance(tree, PolicyTree)
    with pytest.raises(PolicyError, match="steps left"):
        tree.action(TreeNode(3, 0))
    with pytest.raises(PolicyError, match="not in this policy graph"):
        tree.action(TreeNode(2, 999))
    with pytest.raises(PolicyError, match="out of range"):
        tree.next(tree.start_node(tiger().start), 7)
