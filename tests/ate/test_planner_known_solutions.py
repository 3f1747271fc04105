"""A planner that knows where its solves are kept reads the policies from there.

`Planner.solve` with a `KnownSolution` (what the solving stage hands the simulation
workers) must give exactly the policy that `Planner.run` gives, and must not use a noted
entry for another model of the same name, another method, or an entry that is gone.
"""

from __future__ import annotations

import shutil
from dataclasses import replace

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate import planning
from atepomdp.ate.build import build_ate_model
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import Planner
from atepomdp.behaviours import learn_behaviours
from atepomdp.pomdp.policy import AlphaVectorPolicy
from atepomdp.solver.cache import SolutionCache
from atepomdp.solver.pomdpsolve import PomdpSolve


@pytest.fixture(scope="module")
def models() -> list[AteModel]:
    """Sample's D model of one perspective and an S model, one solved exactly, one by grid."""
    behaviours = learn_behaviours(layouts.load("sample"))
    perspective = behaviours.layout.perspectives()[0]
    return [
        build_ate_model(behaviours, perspective, "D"),
        build_ate_model(behaviours, perspective, "S", tasks=behaviours.layout.tasks[:2]),
    ]


def _same(a: AlphaVectorPolicy, b: AlphaVectorPolicy) -> bool:
    """Whether two policies hold the same vectors, actions and names, bit for bit."""
    return (
        a.vectors.tobytes() == b.vectors.tobytes()
        and a.vectors.shape == b.vectors.shape
        and np.array_equal(a.actions, b.actions)
        and list(a.action_names) == list(b.action_names)
    )


def _noted(model: AteModel, method: str) -> tuple[Planner, AlphaVectorPolicy]:
    """A planner that solved ``model`` by ``method`` and noted where, and the policy
    `run` gave."""
    planner = Planner(methods={model.name: method})
    solution = planner.run(model)
    known = planner.locate(model, method, solution)
    assert known is not None and known.method == method
    planner.solutions[model.name] = known
    return planner, solution.policy


@pytest.mark.parametrize("method", ["incprune", "grid"])
def test_a_noted_solve_is_read_back_exactly(
    models: list[AteModel], method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    for model in models:
        planner, expected = _noted(model, method)
        with monkeypatch.context() as patched:  # the known way neither solves nor keys

            def refuse(*_: object, **__: object) -> None:
                raise AssertionError("solved instead of read")

            patched.setattr(PomdpSolve, "solve", refuse)
            patched.setattr(planning, "runtime_beliefs", refuse)
            policy = planner.solve(model)
        assert _same(policy, expected)


def test_a_noted_entry_is_not_used_for_another_model_or_method(models: list[AteModel]) -> None:
    model = models[0]
    planner, _ = _noted(model, "grid")
    other = replace(model, pomdp=replace(model.pomdp, discount=0.5))  # the same name
    assert other.name == model.name
    assert planner._known_policy(other) is None
    changed = Planner(methods={model.name: "incprune"}, solutions=planner.solutions)
    assert changed._known_policy(model) is None
    assert _same(changed.solve(model), Planner(methods={model.name: "incprune"}).solve(model))


def test_a_gone_entry_is_solved_again(models: list[AteModel]) -> None:
    model = models[1]
    planner, expected = _noted(model, "grid")
    shutil.rmtree(SolutionCache().path(planner.solutions[model.name].key))
    assert planner._known_policy(model) is None
    assert _same(planner.solve(model), expected)
    assert SolutionCache().path(planner.solutions[model.name].key).is_dir()  # stored again
