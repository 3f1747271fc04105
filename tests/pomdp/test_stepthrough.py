"""Algorithm 5: the step-through follows the model, updates beliefs exactly, ends at terminal."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from helpers import FIG_3_3, HandBuiltAte

from atepomdp.ate.beliefs import b_partial
from atepomdp.errors import StepthroughError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.stepthrough import belief_history, history, stepthrough, terminal_states


class _Always:
    """A policy that always takes one action."""

    def __init__(self, a: int) -> None:
        self.a = a

    def action(self, b: np.ndarray) -> int:
        return self.a


class _IndicateWhenCertain:
    """Wait until one state holds all the mass, then indicate that state's task."""

    def __init__(self, model: HandBuiltAte) -> None:
        self.model = model

    def action(self, b: np.ndarray) -> int:
        s = int(np.argmax(b))
        if b[s] < 1 - 1e-9:
            return 0
        task = self.model.pomdp.states[s].split("_")[1]
        return 1 + self.model.tasks.index(task)


def test_listening_to_the_tiger_follows_the_model():
    m = tiger()
    steps = list(stepthrough(m, _Always(0), s0=0, rng=np.random.default_rng(3), max_steps=400))
    assert len(steps) == 400  # tiger has no terminal state: max_steps ends it
    up = DiscreteUpdater(m)
    for step in steps:
        assert step.s == 0 and step.sp == 0  # listening never moves the tiger
        assert step.r == -1.0
        assert np.allclose(step.bp, up.update(step.b, step.a, step.z))
    for before, after in itertools.pairwise(steps):
        assert np.array_equal(before.bp, after.b)
    heard_right = np.mean([s.z == 0 for s in steps])
    assert abs(heard_right - 0.85) < 4 * np.sqrt(0.85 * 0.15 / 400)


def test_ate_run_from_x1_waits_three_times_then_indicates_x():
    model = HandBuiltAte(FIG_3_3)
    b0 = b_partial(model, 1)
    steps = list(
        stepthrough(
            model.pomdp,
            _IndicateWhenCertain(model),
            b0,
            s0=model.state("X", 1),
            rng=np.random.default_rng(0),
        )
    )
    frame = history(steps, model.pomdp)
    assert list(frame["a"]) == ["wait", "wait", "wait", "human_X"]
    assert list(frame["z"]) == ["up", "right", "down", "none"]
    assert list(frame["sp"]) == ["t1_X_2", "t1_X_3", "t1_X_4", "terminal"]
    assert list(frame["r"]) == [-1.0, -1.0, -1.0, 100.0]
    assert frame["r_total"].iloc[-1] == 97.0
    assert terminal_states(model.pomdp) == [model.terminal]
    beliefs = belief_history([b0, *(s.bp for s in steps)], model.pomdp.states)
    assert len(beliefs) == 5 * 25
    last = beliefs[beliefs["step"] == 3].set_index("state")["probability"]
    assert last["t1_X_4"] == pytest.approx(1.0)


def test_same_seed_same_history():
    model = HandBuiltAte(FIG_3_3)
    runs = [
        history(
            stepthrough(model.pomdp, _IndicateWhenCertain(model), rng=np.random.default_rng(11)),
            model.pomdp,
        )
        for _ in range(2)
    ]
    assert runs[0].equals(runs[1])
    assert runs[0]["a"].iloc[-1].startswith("human_")


def test_start_state_outside_the_belief_is_refused():
    model = HandBuiltAte(FIG_3_3)
    with pytest.raises(StepthroughError, match="probability 0"):
        next(stepthrough(model.pomdp, _Always(0), b_partial(model, 1), s0=model.state("X", 2)))
