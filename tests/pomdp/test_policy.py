"""Alpha-vector policies and policy-graph controllers, on hand-made vectors whose answers are
worked out by hand, and on the vendored solver's tiger solution."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import run_solver

from atepomdp.errors import PolicyError
from atepomdp.formats.alpha import read_alpha
from atepomdp.formats.pg import read_pg
from atepomdp.pomdp.policy import (
    IMPOSSIBLE,
    AlphaVectorPolicy,
    AlphaVectors,
    PolicyGraph,
    PolicyGraphFile,
)

# two states; action 0 good in state 0, action 2 good in state 1, action 1 a flat hedge
VECTORS = np.array([[10.0, -5.0], [1.0, 1.0], [-5.0, 10.0], [4.0, 4.0]])
ACTIONS = [0, 1, 2, 1]
NAMES = ["left", "hedge", "right", "unused"]


def policy() -> AlphaVectorPolicy:
    """The hand-made two-state policy above."""
    return AlphaVectorPolicy(VECTORS, ACTIONS, NAMES)


def test_value_and_action_at_hand_computed_beliefs() -> None:
    p = policy()
    # b = (1, 0): values 10, 1, -5, 4 -> left, 10
    assert p.value(np.array([1.0, 0.0])) == 10.0
    assert p.action(np.array([1.0, 0.0])) == 0
    assert p.action_name(np.array([1.0, 0.0])) == "left"
    # b = (0.5, 0.5): 2.5, 1, 2.5, 4 -> hedge (vector 3), 4
    assert p.value(np.array([0.5, 0.5])) == 4.0
    assert p.action(np.array([0.5, 0.5])) == 1
    assert p.best_vector(np.array([0.5, 0.5])) == 3
    # b = (0, 1): -5, 1, 10, 4 -> right
    assert p.action(np.array([0.0, 1.0])) == 2


def test_batched_beliefs_match_single_ones() -> None:
    p = policy()
    beliefs = np.random.default_rng(7).dirichlet([1, 1], size=50)
    np.testing.assert_array_equal(p.action(beliefs), [p.action(b) for b in beliefs])
    np.testing.assert_allclose(p.value(beliefs), [p.value(b) for b in beliefs])
    assert p.actionvalues(beliefs).shape == (50, 4)


def test_actionvalues_per_action_and_minus_inf_without_vectors() -> None:
    values = policy().actionvalues(np.array([0.25, 0.75]))
    # left: 2.5 - 3.75 = -1.25; hedge: max(1, 4) = 4; right: -1.25 + 7.5 = 6.25; unused: none
    np.testing.assert_allclose(values[:3], [-1.25, 4.0, 6.25])
    assert values[3] == -np.inf


def test_ties_prefer_lowest_action_then_lowest_vector() -> None:
    # at b = (0.5, 0.5) vectors 0 (action 2), 1 (action 1), 2 (action 1) all give 3
    vectors = np.array([[3.0, 3.0], [2.0, 4.0], [4.0, 2.0], [0.0, 0.0]])
    p = AlphaVectorPolicy(vectors, [2, 1, 1, 0], ["a", "b", "c"])
    b = np.array([0.5, 0.5])
    assert p.action(b) == 1
    assert p.best_vector(b) == 1
    # a tie up to float noise is still a tie (1e-13 below the best)
    noisy = vectors.copy()
    noisy[1] -= 1e-13
    assert AlphaVectorPolicy(noisy, [2, 1, 1, 0], ["a", "b", "c"]).best_vector(b) == 1
    # but a real difference is not
    worse = vectors.copy()
    worse[1] -= 1e-3
    worse[2] -= 1e-3
    assert AlphaVectorPolicy(worse, [2, 1, 1, 0], ["a", "b", "c"]).action(b) == 2


def test_a_remembered_choice_is_the_computed_one_per_belief_and_tolerance() -> None:
    """The choice at a single belief is remembered (a robot meets the same beliefs
    again): asked again, in any order, every belief gets the choice of a fresh policy,
    by its bytes alone; a changed tolerance is a new question, and a full memo starts
    over rather than answer wrongly."""
    beliefs = np.random.default_rng(3).dirichlet([1, 1], size=40)
    fresh = [AlphaVectorPolicy(VECTORS, ACTIONS, NAMES).best_vector(b) for b in beliefs]
    p = policy()
    first = [p.best_vector(b) for b in beliefs]
    again = [p.best_vector(b.copy()) for b in beliefs[::-1]][::-1]
    assert first == again == fresh
    assert p.best_vector(beliefs[0].tolist()) == fresh[0]  # a list is the same belief
    # at (0.5, 0.5) the values are 2.5, 1, 2.5, 4: vector 3 alone is best, but within
    # half of max(1, |4|) = 4 of it lie 2.5 and 2.5 too, and action 0 is the lowest
    hedge = np.array([0.5, 0.5])
    assert p.best_vector(hedge) == 3
    p.tie_tolerance = 0.5
    assert p.best_vector(hedge) == 0
    small = AlphaVectorPolicy(VECTORS, ACTIONS, NAMES)
    monkey = pytest.MonkeyPatch()
    monkey.setattr("atepomdp.pomdp.policy.CHOSEN_MEMO_SIZE", 3)
    try:
        assert [small.best_vector(b) for b in beliefs] == fresh
        assert len(small._chosen) <= 3
    finally:
        monkey.undo()


def test_bad_inputs_are_policy_errors() -> None:
    with pytest.raises(PolicyError, match=r"shape \(3,\)"):
        policy().value(np.array([0.2, 0.3, 0.5]))
    with pytest.raises(PolicyError, match="action 5"):
        AlphaVectorPolicy(VECTORS, [0, 1, 5, 1], NAMES)
    with pytest.raises(PolicyError, match="4 vectors but 3"):
        AlphaVectorPolicy(VECTORS, [0, 1, 2], NAMES)


def test_from_alpha_names_actions_generically() -> None:
    p = AlphaVectorPolicy.from_alpha(AlphaVectors(np.array([0, 2]), np.eye(2)))
    assert p.action_names == ["a0", "a1", "a2"]
    assert p.action_name(np.array([0.2, 0.8])) == "a2"


def test_vectors_are_read_only() -> None:
    p = policy()
    with pytest.raises(ValueError):
        p.vectors[0, 0] = 1.0


def tiger_graph(tiger_solution: Path) -> tuple[PolicyGraph, AlphaVectors]:
    """The vendored solver's converged tiger controller (listen/open-left/open-right)."""
    alpha = read_alpha(f"{tiger_solution}.alpha")
    graph = PolicyGraph(
        read_pg(f"{tiger_solution}.pg"),
        alpha,
        ["listen", "open-left", "open-right"],
        ["tiger-left", "tiger-right"],
    )
    return graph, alpha


def test_tiger_controller_listens_until_two_agreeing_growls(tiger_solution: Path) -> None:
    graph, _ = tiger_graph(tiger_solution)
    node = graph.start_node(np.array([0.5, 0.5]))
    assert graph.action(node) == 0  # listen when unsure
    # tiger heard on the left twice in a row: open the right door (action 2)
    after = graph.next(graph.next(node, 0), 0)
    assert graph.action(after) == 2
    # left then right cancel out: back to the uncertain belief, listen again
    assert graph.action(graph.next(graph.next(node, 0), 1)) == 0
    # once the tiger is certainly on the right (start far right), open the left door
    assert graph.action(graph.start_node(np.array([0.0, 1.0]))) == 1


def test_start_node_agrees_with_the_alpha_policy(tiger_solution: Path) -> None:
    graph, alpha = tiger_graph(tiger_solution)
    p = AlphaVectorPolicy.from_alpha(alpha, ["listen", "open-left", "open-right"])
    for b in np.random.default_rng(3).dirichlet([1, 1], size=200):
        node = graph.start_node(b)
        assert graph.action(node) == p.action(b)


def test_impossible_successor_is_a_clear_error() -> None:
    pg = PolicyGraphFile(np.array([0, 1]), np.array([1, 0]), np.array([[1, IMPOSSIBLE], [0, 1]]))
    graph = PolicyGraph(pg, action_names=["wait", "stop"], observation_names=["up", "none"])
    assert graph.next(0, 0) == 1
    with pytest.raises(PolicyError, match="'none' cannot follow action 'stop' at node 0"):
        graph.next(0, 1)
    with pytest.raises(PolicyError, match="node 7"):
        graph.action(7)
    with pytest.raises(PolicyError, match="observation 2"):
        graph.next(1, 2)
    with pytest.raises(PolicyError, match="value function"):
        graph.start_node(np.array([1.0, 0.0]))


def test_successor_outside_the_graph_names_the_previous_epoch() -> None:
    pg = PolicyGraphFile(np.array([0]), np.array([0]), np.array([[3]]))
    with pytest.raises(PolicyError, match="previous epoch"):
        PolicyGraph(pg).next(0, 0)


def test_graph_of_an_unconverged_run_reads(
    solver_binary: Path, sample_ate_file: Path, tmp_path: Path
) -> None:
    # the ATE model at horizon 3 has `-` entries (after a task action only `none` can be
    # seen); every possible successor still resolves or errors
    argv = [str(solver_binary), "-pomdp", str(sample_ate_file), "-o", str(tmp_path / "h3")]
    proc, _ = run_solver([*argv, "-horizon", "3"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    pg = read_pg(tmp_path / "h3.pg")
    assert (pg.successors == IMPOSSIBLE).any()
    graph = PolicyGraph(pg, read_alpha(tmp_path / "h3.alpha"))
    row, z = np.argwhere(pg.successors == IMPOSSIBLE)[0]
    with pytest.raises(PolicyError, match="cannot follow"):
        graph.next(int(pg.nodes[row]), int(z))
