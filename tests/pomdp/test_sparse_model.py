"""SparsePOMDP: built from any per-action matrices, validated like the dense model,
converted to and from it exactly, and run by the belief update, the simulation and the
evaluation as the dense form is (truths: the definitions, computed here by loops)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from atepomdp.errors import ImpossibleObservation, ModelError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.evaluation import controller_values, evaluate
from atepomdp.pomdp.examples import maze_4x3, tiger
from atepomdp.pomdp.model import SparsePOMDP, TabularPOMDP
from atepomdp.pomdp.policy import PolicyGraph, PolicyGraphFile
from atepomdp.pomdp.stepthrough import stepthrough, terminal_states


def _random_sparse(seed: int, n_s: int = 7, n_a: int = 3, n_z: int = 4) -> TabularPOMDP:
    """A seeded dense model whose rows have one to three non-zero entries."""
    rng = np.random.default_rng(seed)

    def rows(width: int) -> np.ndarray:
        X = np.zeros((n_a, n_s, width))
        for a in range(n_a):
            for r in range(n_s):
                cols = rng.choice(width, size=rng.integers(1, min(3, width) + 1), replace=False)
                X[a, r, cols] = rng.random(len(cols)) + 0.1
        return X / X.sum(axis=2, keepdims=True)

    names = [f"s{i}" for i in range(n_s)]
    return TabularPOMDP(
        names,
        [f"a{i}" for i in range(n_a)],
        [f"z{i}" for i in range(n_z)],
        rows(n_s),
        rows(n_z),
        rng.integers(-3, 4, (n_a, n_s)).astype(float),
        0.9,
        np.eye(n_s)[0],
    )


def test_dense_and_sparse_convert_exactly() -> None:
    """from_dense then to_dense gives the same arrays bit for bit, and the sparse form
    keeps only the non-zero entries."""
    for dense in (tiger(), maze_4x3(), _random_sparse(1)):
        sparse = SparsePOMDP.from_dense(dense)
        sparse.validate()
        assert [m.nnz for m in sparse.T] == [int(np.count_nonzero(t)) for t in dense.T]
        back = sparse.to_dense()
        for name in ("T", "O", "R", "start"):
            assert np.array_equal(getattr(back, name), getattr(dense, name)), name
        assert (back.states, back.actions, back.discount) == (
            dense.states,
            dense.actions,
            dense.discount,
        )


def test_matrices_become_canonical_csr() -> None:
    """Explicit zeros go, duplicate entries are summed, columns come sorted; nested lists
    and COO matrices are accepted."""
    coo = sp.coo_array(([0.25, 0.25, 0.0, 0.5], ([0, 0, 0, 1], [1, 1, 0, 0])), shape=(2, 2))
    m = SparsePOMDP(
        ["a", "b"],
        ["go"],
        ["z"],
        [coo],
        [[[1.0], [1.0]]],
        [[0.0, 1.0]],
        0.5,
        [1.0, 0.0],
    )
    assert m.T[0].format == "csr" and m.T[0].nnz == 2
    assert m.T[0].toarray().tolist() == [[0.0, 0.5], [0.5, 0.0]]
    assert m.problems() == [
        "T row (action, state) (go, a) sums to 0.500000, not 1 (within 1e-05)",
        "T row (action, state) (go, b) sums to 0.500000, not 1 (within 1e-05)",
    ]


def test_problems_are_named_like_the_dense_models() -> None:
    """Shapes, counts, entries that are not probabilities, bad names, bad discount."""
    good = SparsePOMDP.from_dense(tiger())
    assert good.problems() == []
    bad = SparsePOMDP.from_dense(tiger())
    bad.T = bad.T[:2]
    assert "T has 2 matrices, expected one per action" in bad.problems()
    bad = SparsePOMDP.from_dense(tiger())
    bad.O[1] = sp.csr_array(np.full((2, 3), 1 / 3))
    assert any("O[1] has shape (2, 3), expected (2, 2)" in p for p in bad.problems())
    negative = tiger()
    negative.T[0, 0] = [1.5, -0.5]
    found = SparsePOMDP.from_dense(negative).problems()
    assert any("T[listen, tiger-left, tiger-right] = -0.5 is not a probability" in p for p in found)
    assert any("T[listen, tiger-left, tiger-left] = 1.5 is not a probability" in p for p in found)
    named = SparsePOMDP.from_dense(tiger())
    named.states = ["T", "ok"]
    named.discount = 1.5
    found = named.problems()
    assert any("reserved word" in p for p in found) and any("outside [0, 1]" in p for p in found)
    with pytest.raises(ModelError, match="one matrix per action"):
        SparsePOMDP(["a"], ["go"], ["z"], sp.csr_array([[1.0]]), [[[1.0]]], [[0]], 0.5, [1])
    with pytest.raises(ModelError, match="list of names"):
        SparsePOMDP("ab", ["go"], ["z"], [[[1.0]]], [[[1.0]]], [[0]], 0.5, [1])


def _posterior(model: TabularPOMDP, b: np.ndarray, a: int, z: int) -> np.ndarray:
    """b'(s') ∝ O[a, s', z] Σ_s T[a, s, s'] b(s), by loops over the definition."""
    n = model.n_states
    out = np.zeros(n)
    for sp_ in range(n):
        out[sp_] = model.O[a, sp_, z] * sum(model.T[a, s, sp_] * b[s] for s in range(n))
    return out / out.sum()


def test_the_belief_update_of_the_sparse_form() -> None:
    """Every (b, a, z) of a seeded model: the sparse update is the definition's posterior,
    and an impossible observation is refused as in the dense form."""
    dense = _random_sparse(5)
    updater = DiscreteUpdater(SparsePOMDP.from_dense(dense))
    rng = np.random.default_rng(0)
    checked = impossible = 0
    beliefs = [rng.dirichlet(np.ones(dense.n_states) * 0.3) for _ in range(20)]
    for b in beliefs + list(np.eye(dense.n_states)):
        for a in range(dense.n_actions):
            for z in range(dense.n_observations):
                truth = dense.O[a, :, z] @ (b @ dense.T[a])
                if truth <= 1e-12:
                    with pytest.raises(ImpossibleObservation):
                        updater.update(b, a, z)
                    impossible += 1
                    continue
                assert updater.probability(b, a, z) == pytest.approx(truth, rel=1e-12)
                np.testing.assert_allclose(
                    updater.update(b, a, z), _posterior(dense, b, a, z), rtol=1e-12, atol=1e-15
                )
                checked += 1
    assert checked > 100 and impossible > 0


class _Cycle:
    """Actions 0, 1, 2, 0, ... whatever the belief: the same run on either form."""

    def __init__(self) -> None:
        self.t = 0

    def action(self, b: np.ndarray) -> int:
        self.t += 1
        return (self.t - 1) % 3


def test_simulation_and_evaluation_of_the_sparse_form() -> None:
    """The same seed draws the same states and observations from either form (the draw
    over a row's non-zero entries picks what the dense row picks), so stepthrough and
    evaluate agree; the exact value of a controller is the same number."""
    dense = _random_sparse(9)
    sparse = SparsePOMDP.from_dense(dense)
    runs = []
    for model in (dense, sparse):
        steps = stepthrough(model, _Cycle(), rng=np.random.default_rng(3), max_steps=40)
        runs.append([(st.s, st.a, st.sp, st.z, st.r) for st in steps])
    assert runs[0] == runs[1] and len(runs[0]) == 40
    returns = [
        evaluate(model, _Cycle(), episodes=30, horizon=15, seed=4).returns["return"].tolist()
        for model in (dense, sparse)
    ]
    assert returns[0] == returns[1]
    assert terminal_states(sparse) == terminal_states(dense)
    nodes = np.arange(3)
    cycle = PolicyGraph(PolicyGraphFile(nodes, nodes, np.tile((nodes[:, None] + 1) % 3, 4)))
    values, again = controller_values(dense, cycle), controller_values(sparse, cycle)
    assert sorted(values) == sorted(again) == [0, 1, 2]
    assert max(np.abs(v).max() for v in values.values()) > 1.0
    for node, value in values.items():
        np.testing.assert_allclose(again[node], value, rtol=0, atol=1e-12)
