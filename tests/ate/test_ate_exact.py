"""The vendored solver is exact on the project's own models.

Every ATE model of the Sample layout (D for each perspective; S for a few task subsets) is
solved with incprune at horizon = longest trajectory + 2, and its value function is compared
with brute-force expectimax (`helpers.Expectimax`, which knows nothing of alpha vectors):

    V_h(b) = max_a [ b·R_a + γ Σ_z P(z | b, a) V_{h−1}(b_a^z) ],   V_0 = 0.

The beliefs: b_full and every b_partial(k) (computed here from the model's
manifest; for D also restricted to every subset of tasks, as at run time) and a few thousand
seeded random ones. Then the grid method seeded with the run-time beliefs must give the same
values at those beliefs.
"""

from __future__ import annotations

import itertools
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from helpers import Expectimax, shipped_behaviours

from atepomdp.ate import AteModel, build_ate_model
from atepomdp.solver.pomdpsolve import PomdpSolve

SEED = 20261212
N_RANDOM = 3000

# (perspective, variant, tasks or None for all of that perspective's)
CASES = [
    ("H", "D", None),
    ("A", "D", None),
    ("B", "D", None),
    ("C", "D", None),
    ("D", "D", None),
    ("H", "S", None),
    ("H", "S", ("A", "B")),
    ("H", "S", ("B", "C", "D")),
    ("A", "S", ("C", "D")),
    ("D", "S", ("A", "B", "C")),
]


@cache
def ate(perspective: str, variant: str, tasks: tuple[str, ...] | None) -> AteModel:
    """One Sample ATE model."""
    return build_ate_model(shipped_behaviours("sample"), perspective, variant, tasks=tasks)


def case_id(case: tuple) -> str:
    """A readable test id: perspective-variant[-tasks]."""
    perspective, variant, tasks = case
    return f"{perspective}-{variant}" + (f"-{''.join(tasks)}" if tasks else "")


# --------------------------------------------------------------- beliefs from the manifest


def runtime_beliefs(model: AteModel, subsets: bool) -> dict[str, np.ndarray]:
    """b_full and b_partial(k) for k = 0..longest, named; for every subset of the tasks
    when `subsets` (a D model serves every set of remaining tasks), else for all of them."""
    manifest = model.manifest()
    n = len(manifest["states"])
    tasks = list(manifest["tasks"])
    groups = [tasks]
    if subsets:
        groups = [
            list(c) for r in range(1, len(tasks) + 1) for c in itertools.combinations(tasks, r)
        ]
    beliefs: dict[str, np.ndarray] = {}
    for group in groups:
        label = "".join(group)
        states = [s for s in manifest["states"] if s["task"] in group]
        full = np.zeros(n)
        full[[s["index"] for s in states]] = 1.0
        beliefs[f"b_full[{label}]"] = full / full.sum()
        for k in range(max(s["k"] for s in states) + 1):
            at_k = [s["index"] for s in states if s["k"] == k]
            partial = np.zeros(n)
            partial[at_k] = 1.0
            beliefs[f"b_partial({k})[{label}]"] = partial / partial.sum()
    return beliefs


def random_beliefs(n_states: int, rng: np.random.Generator) -> np.ndarray:
    """Dense Dirichlet beliefs, beliefs on random supports, and near-corner beliefs."""
    third = N_RANDOM // 3
    dense = rng.dirichlet(np.ones(n_states), size=third)
    sparse = rng.dirichlet(np.full(n_states, 0.5), size=third)
    sparse *= rng.random((third, n_states)) < 0.25
    corner = np.eye(n_states)[rng.integers(n_states, size=N_RANDOM - 2 * third)] * 0.9
    corner += 0.1 * rng.dirichlet(np.ones(n_states), size=len(corner))
    beliefs = np.vstack([dense, sparse, corner])
    empty = beliefs.sum(axis=1) == 0
    beliefs[empty, rng.integers(n_states, size=int(empty.sum()))] = 1.0
    return beliefs / beliefs.sum(axis=1, keepdims=True)


# --------------------------------------------------------------- the exactness checks


@pytest.fixture(scope="module")
def solved(solver_binary: Path) -> dict:
    """Each case solved exactly once (incprune, horizon = longest trajectory + 2)."""
    results = {}
    for case in CASES:
        model = ate(*case)
        results[case] = PomdpSolve("incprune", horizon=model.horizon, binary=solver_binary).solve(
            model.pomdp
        )
    return results


def assert_values_equal(ours: np.ndarray, truth: np.ndarray, names: list[str]) -> None:
    """|V_ours − V_brute| ≤ 1e-6 max(1, |V|) everywhere, naming the worst belief if not."""
    error = np.abs(ours - truth) / np.maximum(1.0, np.abs(truth))
    worst = int(np.argmax(error))
    assert error[worst] <= 1e-6, (
        f"{names[worst]}: solver {ours[worst]!r}, brute force {truth[worst]!r}"
    )


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_incprune_equals_brute_force(case: tuple, solved: dict) -> None:
    perspective, variant, _ = case
    model = ate(*case)
    solution = solved[case]
    named = runtime_beliefs(model, subsets=variant == "D")
    rng = np.random.default_rng([SEED, ord(perspective), ord(variant), len(model.tasks)])
    beliefs = np.vstack([*named.values(), random_beliefs(model.pomdp.n_states, rng)])
    names = [*named, *(f"random {i}" for i in range(N_RANDOM))]
    truth = Expectimax(model.pomdp).values(beliefs, model.horizon)
    assert_values_equal(solution.policy.value(beliefs), truth, names)
    # sanity of the truth itself: certain of a task, D names it after nothing (+100)
    if variant == "D":
        first = model.state(model.tasks[0], 1)
        point = np.zeros(model.pomdp.n_states)
        point[first] = 1.0
        assert Expectimax(model.pomdp).values(point, model.horizon)[0] == pytest.approx(100.0)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_seeded_grid_equals_brute_force_at_its_seeds(case: tuple, solver_binary: Path) -> None:
    variant = case[1]
    model = ate(*case)
    named = runtime_beliefs(model, subsets=variant == "D")
    seeds = np.vstack(list(named.values()))
    grid = PomdpSolve(
        "grid", horizon=model.horizon, binary=solver_binary, fg_type="search", fg_beliefs=seeds
    ).solve(model.pomdp)
    truth = Expectimax(model.pomdp).values(seeds, model.horizon)
    assert_values_equal(grid.policy.value(seeds), truth, list(named))
