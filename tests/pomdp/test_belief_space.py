"""Belief-space samples and node beliefs: simplex membership, grid counts, reachability by
Bayes updates, and the analytic beliefs behind tiger's controller nodes."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from atepomdp.errors import BeliefError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.belief_space import (
    belief_trajectories,
    estimate_belief_for_nodes,
    regular_grid,
    sample_belief_space,
)
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.spec import from_spec
from atepomdp.solver.pomdpsolve import PomdpSolve


@pytest.fixture(scope="module")
def model():
    return tiger()


@pytest.fixture(scope="module")
def graph(model, solver_binary):
    return PomdpSolve(binary=solver_binary).solve(model).graph


def _four_states():
    return from_spec(
        states=4,
        actions=2,
        observations=2,
        T={"a0": "identity", "a1": "uniform"},
        O={"a0": [[0.9, 0.1], [0.6, 0.4], [0.3, 0.7], [0.1, 0.9]], "a1": "uniform"},
        R={"a0": -1, "a1": [5, 0, 0, -5]},
        discount=0.9,
    )


def test_random_beliefs_are_seeded_points_of_the_simplex():
    m = _four_states()
    first = sample_belief_space(m, 500, "random", seed=4)
    assert first.shape == (500, 4)
    assert np.all(first >= 0) and np.allclose(first.sum(axis=1), 1.0)
    assert np.array_equal(first, sample_belief_space(m, 500, "random", seed=4))
    assert not np.array_equal(first, sample_belief_space(m, 500, "random", seed=5))
    # uniform on the simplex: each coordinate has mean 1/|S|
    assert np.allclose(first.mean(axis=0), 0.25, atol=0.03)


def test_regular_grid_is_the_finest_with_at_most_n_points():
    m = _four_states()
    points = sample_belief_space(m, 100, "regular")
    # C(r + 3, 3) <= 100 < C(r + 4, 3): r = 6 gives 84 points, r = 7 gives 120
    assert len(points) == math.comb(6 + 3, 3) == 84
    assert np.allclose(points * 6, np.round(points * 6))
    assert np.allclose(points.sum(axis=1), 1.0)
    assert len({tuple(p) for p in points}) == len(points)
    for corner in np.eye(4):
        assert any(np.array_equal(corner, p) for p in points)
    assert np.array_equal(sample_belief_space(m, 3, "regular"), regular_grid(4, 1))


def test_trajectory_beliefs_follow_bayes_updates(model):
    beliefs = sample_belief_space(model, 60, "trajectories", seed=2, horizon=5)
    assert len(beliefs) == 60
    updater = DiscreteUpdater(model)
    assert np.array_equal(beliefs[0], model.start)
    for before, after in itertools.pairwise(beliefs):
        if np.array_equal(after, model.start):
            continue  # a new episode (or a reset by opening a door)
        successors = [
            updater.update(before, a, z)
            for a in range(model.n_actions)
            for z in range(model.n_observations)
        ]
        assert any(np.allclose(after, s) for s in successors)


def test_belief_trajectories_have_one_row_per_step(model):
    paths = belief_trajectories(model, 3, seed=1, horizon=6)
    assert [len(p) for p in paths] == [7, 7, 7]
    assert all(np.array_equal(p[0], model.start) for p in paths)


def test_node_beliefs_of_tigers_controller_are_the_bayes_posteriors(model, graph):
    beliefs = estimate_belief_for_nodes(model, graph, episodes=60, seed=0)
    start = graph.start_node(model.start)
    # the start node acts at the start belief, and again after every door (a reset)
    assert np.allclose(beliefs[start], [0.5, 0.5])
    left = 0  # observation tiger-left
    once = graph.next(start, left)
    assert model.actions[graph.action(once)] == "listen"
    assert np.allclose(beliefs[once], [0.85, 0.15])
    twice = graph.next(once, left)
    p = 0.85**2 / (0.85**2 + 0.15**2)
    assert np.allclose(beliefs[twice], [p, 1 - p])
    for node, b in beliefs.items():
        assert np.isnan(b).all() or np.isclose(b.sum(), 1.0), node


def test_sampled_node_beliefs_lie_in_their_nodes_regions(model, graph):
    beliefs = estimate_belief_for_nodes(model, graph, "sample", n=400, seed=3)
    seen = [node for node, b in beliefs.items() if not np.isnan(b).any()]
    assert len(seen) >= 3
    for node in seen:
        # a vector's region is convex: the mean of beliefs where it is best is in it
        assert graph.start_node(beliefs[node]) == node


def test_unknown_methods_are_refused(model, graph):
    with pytest.raises(BeliefError, match="unknown method"):
        sample_belief_space(model, 5, "sobol")
    with pytest.raises(BeliefError, match="positive"):
        sample_belief_space(model, 0)
    with pytest.raises(BeliefError, match="unknown method"):
        estimate_belief_for_nodes(model, graph, "witness")
