"""Time-dependent episodes: stages chained through terminal values give the values and
actions of a brute-force recursion over the time-varying models."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from helpers import SEED

from atepomdp.errors import SolverError
from atepomdp.pomdp.examples import corridor, tiger
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.policy import AlphaVectors
from atepomdp.solver.stages import Stage, solve_stages


def staged_q(models: list[TabularPOMDP], b: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    """Q of every action at (unnormalised) belief ``b`` when ``models[0]`` governs this step
    and the rest the steps after, then ``terminal`` (vectors, rows) values the end: the
    recursion written out, knowing nothing of alpha vectors or stages."""
    model, rest = models[0], models[1:]
    q = np.empty(model.n_actions)
    for a in range(model.n_actions):
        later = 0.0
        for z in range(model.n_observations):
            successor = (b @ model.T[a]) * model.O[a, :, z]
            if successor.sum() <= 0:
                continue
            if rest:
                later += staged_q(rest, successor, terminal).max()
            else:
                later += (terminal @ successor).max()
        q[a] = b @ model.R[a] + model.discount * later
    return q


def per_step(stages: list[tuple[TabularPOMDP, int]]) -> list[TabularPOMDP]:
    """The model of every step of the episode."""
    return [model for model, horizon in stages for _ in range(horizon)]


def beliefs(n_states: int, count: int) -> np.ndarray:
    """Seeded beliefs, corners included."""
    rng = np.random.default_rng(SEED)
    return np.vstack([np.eye(n_states), rng.dirichlet(np.ones(n_states), count)])


def costly_tiger() -> TabularPOMDP:
    """Tiger whose listening costs 5 and whose discount is 0.9: a second stage that
    differs from the first in rewards and discount."""
    model = tiger(0.95)
    R = model.R.copy()
    R[model.action_index("listen")] = -5.0
    return dataclasses.replace(model, R=R, discount=0.9)


def test_stages_of_one_model_are_one_solve(solver_binary: Path) -> None:
    """Horizons 2 + 3 of tiger value every belief as one horizon-5 solve does, and as
    the recursion does."""
    model = tiger(0.95)
    staged = solve_stages([(model, 2), (model, 3)], binary=solver_binary)
    points = beliefs(2, 6)
    truth = [staged_q(per_step([(model, 5)]), b, np.zeros((1, 2))).max() for b in points]
    np.testing.assert_allclose(staged.value(points), truth, atol=1e-6)
    assert staged.horizon == 5


def test_changing_models_match_the_recursion(solver_binary: Path) -> None:
    """Three stages with other rewards and discounts, and terminal values: the first
    stage's value and every step's best action agree with the recursion."""
    cheap, costly = tiger(0.95), costly_tiger()
    stages = [(cheap, 2), (costly, 1), (cheap, 2)]
    terminal = AlphaVectors(np.array([0, 0]), np.array([[3.0, -1.0], [-1.0, 3.0]]))
    staged = solve_stages(stages, terminal_values=terminal, binary=solver_binary)
    steps = per_step(stages)
    points = beliefs(2, 8)
    for t in range(staged.horizon):
        assert staged.model_at(t) is steps[t]
        for b in points:
            q = staged_q(steps[t:], b, terminal.vectors)
            value = staged.policy_at(t).value(b)
            assert value == pytest.approx(q.max(), abs=1e-6), (t, b)
            # the chosen action is optimal (ties allowed)
            assert q[staged.action(b, t)] == pytest.approx(q.max(), abs=1e-6), (t, b)


def test_later_stages_change_the_first_steps(solver_binary: Path) -> None:
    """A stage's terminal values are the next stage's: with a costly second stage the
    first stage's values differ from those of a first stage solved alone."""
    cheap, costly = tiger(0.95), costly_tiger()
    chained = solve_stages([(cheap, 2), (costly, 2)], binary=solver_binary)
    alone = solve_stages([(cheap, 2)], binary=solver_binary)
    points = beliefs(2, 4)
    assert not np.allclose(chained.value(points), alone.value(points))


def test_a_larger_model_in_stages(solver_binary: Path) -> None:
    """A corridor with a terminal vector per state: staged values match the recursion."""
    model = corridor()
    stages = [(model, 1), (dataclasses.replace(model, discount=0.5), 2)]
    rng = np.random.default_rng(SEED)
    terminal = rng.normal(size=model.n_states)
    staged = solve_stages(stages, terminal_values=terminal, binary=solver_binary)
    for b in beliefs(model.n_states, 3):
        truth = staged_q(per_step(stages), b, terminal[None, :]).max()
        assert staged.value(b) == pytest.approx(truth, abs=1e-6)


def test_bad_stages_are_refused() -> None:
    """No stages, a horizon below 1, states that differ, options the stages set: each a
    SolverError saying what is wrong."""
    model = tiger()
    with pytest.raises(SolverError, match="at least one stage"):
        solve_stages([])
    with pytest.raises(SolverError, match="stage 1: the horizon must be a whole number"):
        solve_stages([Stage(model, 1), Stage(model, 0)])
    with pytest.raises(SolverError, match="stage 1: its states differ"):
        solve_stages([(model, 1), (corridor(), 1)])
    with pytest.raises(SolverError, match="'horizon'"):
        solve_stages([(model, 1)], horizon=3)
    staged = solve_stages([(model, 1)])
    with pytest.raises(SolverError, match="step 1 is outside"):
        staged.policy_at(1)
