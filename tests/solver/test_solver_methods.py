"""`PomdpSolve` with pomdp-solve's seeded and approximate methods: `rand_seed` and the
mcgs options reach the binary, the same seed gives the same solution, and a bad seed is
refused before anything runs."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import Expectimax, sample_beliefs

from atepomdp.errors import SolverOptionError
from atepomdp.pomdp.examples import tiger
from atepomdp.solver.pomdpsolve import PomdpSolve


def _mcgs(seed: object) -> np.ndarray:
    options = {"rand_seed": seed, "mcgs_num_traj": 30, "mcgs_traj_length": 8}
    solution = PomdpSolve("mcgs", horizon=4, **options).solve(tiger())
    return solution.policy.value(sample_beliefs(2, 200))


def test_mcgs_is_a_lower_bound_the_same_for_the_same_seed() -> None:
    """Point-based backups at simulated beliefs: never above the exact horizon-4 value,
    and a seed given as a triple or as S1:S2:S3 gives the same value function."""
    values = _mcgs((4, 5, 6))
    np.testing.assert_array_equal(values, _mcgs("4:5:6"))
    exact = Expectimax(tiger()).values(sample_beliefs(2, 200), 4)
    assert np.all(values <= exact + 1e-9 * np.maximum(1.0, np.abs(exact)))


@pytest.mark.parametrize("seed", ["1:2", (1, 2, -3), "a:b:c", 7])
def test_a_bad_seed_is_refused(seed: object) -> None:
    with pytest.raises(SolverOptionError, match="rand_seed"):
        PomdpSolve("mcgs", horizon=2, rand_seed=seed)


@pytest.mark.parametrize("method", ["witness", "twopass", "linsup"])
def test_random_seed_beliefs_leave_the_exact_methods_exact(method: str) -> None:
    """-alg_rand adds random starting beliefs to the search; the set stays incprune's."""
    exact = PomdpSolve(horizon=6).solve(tiger())
    seeded = PomdpSolve(method, horizon=6, alg_rand=5, rand_seed=(1, 2, 3)).solve(tiger())
    x = sample_beliefs(2, 500)
    assert len(seeded.policy) == len(exact.policy)
    np.testing.assert_allclose(seeded.policy.value(x), exact.policy.value(x), rtol=1e-9)
