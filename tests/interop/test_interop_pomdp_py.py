"""pomdp_py both ways: a round trip keeps every array, pomdp_py's own tiger is ours, and
pomdp_py's solver bridge on our agent finds the value we find."""

from __future__ import annotations

import os

import numpy as np
import pytest

pomdp_py = pytest.importorskip(
    "pomdp_py", reason="the interop extra is not installed (pip install 'atepomdp[interop]')"
)

from atepomdp.errors import InteropError  # noqa: E402
from atepomdp.interop.pomdp_py import from_pomdp_py, to_pomdp_py, valid_names  # noqa: E402
from atepomdp.pomdp.examples import corridor, tiger  # noqa: E402
from atepomdp.solver.pomdpsolve import PomdpSolve  # noqa: E402


def _same(a, b) -> None:
    assert (a.states, a.actions, a.observations) == (b.states, b.actions, b.observations)
    for field in ("T", "O", "R", "start"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.discount == b.discount


@pytest.mark.parametrize("make", [tiger, corridor])
def test_round_trip_keeps_every_array(make):
    model = make()
    _same(from_pomdp_py(to_pomdp_py(model), discount=model.discount), model)


def test_pomdp_py_tiger_is_our_tiger():
    from pomdp_py.problems.tiger.tiger_problem import TigerProblem

    problem = TigerProblem.create("tiger-left", 0.5, 0.15)
    carried = from_pomdp_py(problem, discount=0.75, order="name")
    ours = tiger()
    assert carried.states == ours.states and carried.observations == ours.observations
    assert carried.actions == ours.actions
    # pomdp_py's tiger keeps a state with probability 1 - 1e-9 when listening
    assert np.allclose(carried.T, ours.T, atol=1e-8)
    assert np.array_equal(carried.O, ours.O)
    assert np.allclose(carried.R, ours.R)
    assert np.array_equal(carried.start, ours.start)


def test_pomdp_py_solver_bridge_finds_our_value(solver_binary, tmp_path, monkeypatch):
    model = tiger()
    agent = to_pomdp_py(model)
    monkeypatch.chdir(tmp_path)  # vi_pruning writes its files where it runs
    saved = os.dup(1)
    try:  # it lets the solver print to the terminal
        os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
        policy = pomdp_py.vi_pruning(
            agent,
            str(solver_binary),
            discount_factor=0.75,
            options=["-horizon", "5"],
            remove_generated_files=True,
        )
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    ours = PomdpSolve(horizon=5, binary=solver_binary).solve(model).policy.value(model.start)
    assert policy.value(agent.belief) == pytest.approx(ours, abs=1e-6)


def test_sampling_follows_the_arrays_and_its_seed():
    model = tiger()
    agent = to_pomdp_py(model, seed=5)
    listen = agent.all_actions[0]
    left = agent.all_states[0]
    heard = [agent.observation_model.sample(left, listen).name for _ in range(2000)]
    share = heard.count("tiger-left") / len(heard)
    assert abs(share - 0.85) < 4 * np.sqrt(0.85 * 0.15 / 2000)
    again = to_pomdp_py(model, seed=5)
    assert [again.observation_model.sample(left, listen).name for _ in range(2000)] == heard


class _Endless(pomdp_py.TransitionModel):
    """A transition model whose states cannot be listed."""

    def probability(self, next_state, state, action):
        return 1.0

    def sample(self, state, action):
        return state


def test_models_that_cannot_be_enumerated_are_refused():
    agent = to_pomdp_py(tiger())
    agent.set_models(transition_model=_Endless())
    with pytest.raises(InteropError, match="cannot enumerate its states"):
        from_pomdp_py(agent)


def test_names_become_valid_pomdp_names():
    assert valid_names(["a b", "1st", "values", "a_b", "a b"]) == [
        "a_b",
        "x1st",
        "values_",
        "a_b-2",
        "a_b-3",
    ]
