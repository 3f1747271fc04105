"""Policy evaluation: simulated returns against the solver's values, exact controller values
against brute force and analytic sums, seeds, processes and regret."""

from __future__ import annotations

import math

import numpy as np
import pytest

from atepomdp.errors import EvaluationError
from atepomdp.pomdp.evaluation import (
    controller_values,
    default_horizon,
    evaluate,
    evaluate_exact,
    regret,
)
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.policy import PolicyGraph, PolicyGraphFile
from atepomdp.pomdp.spec import from_spec
from atepomdp.pomdp.stepthrough import history, stepthrough
from atepomdp.solver.pomdpsolve import PomdpSolve


@pytest.fixture(scope="module")
def model():
    return tiger()


@pytest.fixture(scope="module")
def converged(model, solver_binary):
    """Tiger solved until it converged: a closed policy graph."""
    solution = PomdpSolve(binary=solver_binary).solve(model)
    assert isinstance(solution.graph, PolicyGraph)
    return solution


@pytest.fixture(scope="module")
def four_steps(model, solver_binary):
    """Tiger solved for 4 epochs: a policy tree."""
    solution = PomdpSolve(horizon=4, binary=solver_binary).solve(model)
    assert solution.graph is not None and solution.graph.horizon == 4
    return solution


class _Always:
    """A policy that always takes one action (picklable for worker processes)."""

    def __init__(self, a: int) -> None:
        self.a = a

    def action(self, b: np.ndarray) -> int:
        return self.a


def test_tiger_optimal_policy_earns_its_value_within_the_95_interval(model, converged):
    # 40 steps leave out less than 0.75^40 * 100 / 0.25 = 0.004 of the return
    result = evaluate(model, converged.policy, episodes=400, horizon=40, seed=0)
    value = converged.policy.value(model.start)
    assert result.stderr > 0
    assert result.low <= value <= result.high
    assert result.low == pytest.approx(result.mean - 1.959963984540054 * result.stderr)
    assert list(result.returns.columns) == [
        "episode",
        "return",
        "total_reward",
        "steps",
        "terminated",
    ]
    assert list(result.returns["episode"]) == list(range(400))


def test_following_a_policy_tree_earns_its_exact_value(model, four_steps):
    exact = evaluate_exact(model, four_steps.graph)
    result = evaluate(model, four_steps.graph, episodes=1000, seed=3)
    assert result.horizon == 4
    assert (result.returns["steps"] == 4).all()
    assert result.low <= exact <= result.high


def test_exact_value_of_the_converged_graph_is_the_solvers(model, converged):
    b0 = model.start
    assert evaluate_exact(model, converged.graph, b0) == pytest.approx(
        converged.policy.value(b0), abs=1e-6
    )
    # every node of the closed graph is worth its own vector
    values = controller_values(model, converged.graph)
    for row, node in enumerate(converged.graph.nodes):
        assert np.allclose(values[int(node)], converged.policy.vectors[row], atol=1e-6)


def test_exact_value_of_the_horizon_tree_is_the_solvers(model, four_steps):
    for b in ([0.5, 0.5], [0.9, 0.1], [0.2, 0.8]):
        assert evaluate_exact(model, four_steps.graph, np.array(b)) == pytest.approx(
            four_steps.policy.value(np.array(b)), abs=1e-6
        )


def _brute_force(model, controller, b0: np.ndarray, steps: int) -> float:
    """The expected discounted return by enumerating every observation sequence forwards:
    the unnormalised state distribution along each branch times the rewards."""

    def branch(weights: np.ndarray, node, t: int) -> float:
        a = controller.action(node)
        value = (model.discount**t) * float(weights @ model.R[a])
        if t == steps - 1:
            return value
        for z in range(model.n_observations):
            after = (weights @ model.T[a]) * model.O[a][:, z]
            if after.sum() > 0:
                value += branch(after, controller.next(node, z), t + 1)
        return value

    return branch(np.asarray(b0, dtype=float), controller.start_node(b0), 0)


def test_exact_tree_value_matches_brute_force_enumeration(model, four_steps):
    b0 = np.array([0.3, 0.7])
    assert evaluate_exact(model, four_steps.graph, b0) == pytest.approx(
        _brute_force(model, four_steps.graph, b0, 4), abs=1e-9
    )


def test_shorter_horizons_follow_the_first_steps(model, four_steps, converged):
    b0 = model.start
    tree = four_steps.graph
    assert evaluate_exact(model, tree, b0, horizon=2) == pytest.approx(
        _brute_force(model, tree, b0, 2), abs=1e-9
    )
    graph = converged.graph
    assert evaluate_exact(model, graph, b0, horizon=3) == pytest.approx(
        _brute_force(model, graph, b0, 3), abs=1e-9
    )


def test_same_seed_same_returns_and_processes_change_nothing(model, converged):
    one = evaluate(model, converged.policy, episodes=40, horizon=15, seed=11)
    again = evaluate(model, converged.policy, episodes=40, horizon=15, seed=11)
    two = evaluate(model, converged.policy, episodes=40, horizon=15, seed=11, jobs=2)
    other = evaluate(model, converged.policy, episodes=40, horizon=15, seed=12)
    assert one.returns.equals(again.returns)
    assert one.returns.equals(two.returns)
    assert not one.returns.equals(other.returns)
    graph_two = evaluate(model, converged.graph, episodes=40, horizon=15, seed=11, jobs=2)
    graph_one = evaluate(model, converged.graph, episodes=40, horizon=15, seed=11)
    assert graph_one.returns.equals(graph_two.returns)


def test_always_listening_costs_the_geometric_sum(model):
    result = evaluate(model, _Always(0), episodes=3, horizon=10)
    expected = -sum(0.75**t for t in range(10))
    assert np.allclose(result.returns["return"], expected)
    assert (result.returns["total_reward"] == -10).all()
    assert result.stderr == 0.0


def test_progress_counts_every_episode(model, converged):
    seen: list[int] = []
    evaluate(model, converged.policy, episodes=25, horizon=5, progress=seen.append)
    assert sum(seen) == 25
    seen.clear()
    evaluate(model, converged.policy, episodes=25, horizon=5, jobs=2, progress=seen.append)
    assert sum(seen) == 25


def test_default_horizon_drops_less_than_the_tolerance(model):
    h = default_horizon(model, 1e-6)
    bound = 100.0 / (1 - 0.75)
    assert 0.75**h * bound < 1e-6 <= 0.75 ** (h - 1) * bound


def test_regret_against_the_optimum(model, converged, four_steps):
    b0 = model.start
    value = converged.policy.value(b0)
    assert regret(converged.policy, converged.policy, b0) == 0.0
    listening = evaluate(model, _Always(0), episodes=2, horizon=200)
    assert regret(listening, converged.policy, b0) == pytest.approx(value + 4.0, abs=1e-6)
    tree_value = evaluate_exact(model, four_steps.graph, b0)
    assert regret(four_steps.graph, converged.graph, b0, pomdp=model) == pytest.approx(
        evaluate_exact(model, converged.graph, b0) - tree_value
    )
    with pytest.raises(EvaluationError, match="needs the model"):
        regret(four_steps.graph, converged.policy, b0)


def _chain(discount: float = 1.0):
    """s0 -> s1 -> end under `go` (reward -1 each), `stay` keeps the state at reward -1;
    `end` is absorbing and free."""
    return from_spec(
        states=["s0", "s1", "end"],
        actions=["go", "stay"],
        observations=["beep"],
        T={"go": {"s0": "s1", "s1": "end", "end": "end"}, "stay": "identity"},
        O={"*": "uniform"},
        R=[("*", "s0", -1), ("*", "s1", -1)],
        discount=discount,
        start="s0",
    )


def _one_node(action: int) -> PolicyGraph:
    """A controller of one node that always takes ``action``."""
    rows = PolicyGraphFile(np.array([0]), np.array([action]), np.array([[0]]))
    return PolicyGraph(rows, None, ["go", "stay"], ["beep"])


def test_undiscounted_controller_that_reaches_the_terminal_state():
    chain = _chain()
    assert controller_values(chain, _one_node(0))[0] == pytest.approx([-2.0, -1.0, 0.0])
    simulated = evaluate(chain, _Always(0), episodes=5)
    assert (simulated.returns["return"] == -2.0).all()
    assert simulated.returns["terminated"].all()


def test_undiscounted_controller_that_never_ends_is_refused():
    with pytest.raises(EvaluationError, match="terminal state"):
        controller_values(_chain(), _one_node(1))
    endless = from_spec(
        states=2,
        actions=1,
        observations=1,
        T={"*": "identity"},
        O={"*": "uniform"},
        R=[[-1, -1]],
        discount=1.0,
    )
    with pytest.raises(EvaluationError, match="give a horizon"):
        evaluate(endless, _Always(0), episodes=1)


def test_bad_requests_are_refused(model, converged, four_steps):
    with pytest.raises(EvaluationError, match="longer than the policy tree"):
        evaluate(model, four_steps.graph, episodes=1, horizon=5)
    with pytest.raises(EvaluationError, match="not a policy"):
        evaluate(model, object(), episodes=1)
    with pytest.raises(EvaluationError, match="episodes"):
        evaluate(model, converged.policy, episodes=0)
    with pytest.raises(EvaluationError, match="b0"):
        evaluate(model, converged.policy, episodes=1, b0=np.array([0.7, 0.7]))


def test_a_solution_stands_for_its_controller(model, converged):
    by_solution = evaluate(model, converged, episodes=30, horizon=10, seed=2)
    by_graph = evaluate(model, converged.graph, episodes=30, horizon=10, seed=2)
    assert by_solution.returns.equals(by_graph.returns)
    assert evaluate_exact(model, converged) == pytest.approx(evaluate_exact(model, converged.graph))


def test_history_gains_the_discounted_return(model):
    steps = list(stepthrough(model, _Always(0), s0=0, rng=np.random.default_rng(1), max_steps=5))
    frame = history(steps, model)
    assert list(frame["r_total"]) == [-1.0, -2.0, -3.0, -4.0, -5.0]
    expected = np.cumsum([-(0.75**t) for t in range(5)])
    assert np.allclose(frame["discounted_return"], expected)
    assert math.isclose(frame["discounted_return"].iloc[-1], -(1 - 0.75**5) / 0.25)
