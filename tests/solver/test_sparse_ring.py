"""A 10^4-state model end to end in sparse form: a deterministic ring (left, right, stay;
one observation; seeded sparse rewards; start at one state) is written small, read back
equal, and solved by the grid method seeded with the corner beliefs it can reach: the
belief stays a point, so the value at the start is the horizon-H value of the
deterministic problem, computed here by dynamic programming. And a small model solved in
its dense and its sparse form gives the same files."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from atepomdp.formats.pomdp_read import read_pomdp
from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.pomdp.examples import maze_4x3, ring, tiger
from atepomdp.pomdp.model import SparsePOMDP
from atepomdp.solver.pomdpsolve import PomdpSolve, _has_zero_closed_set

N_STATES = 10_000
HORIZON = 12
DISCOUNT = 0.95


def moves(n: int = N_STATES) -> list[np.ndarray]:
    """Each action's successor of every cell, from the ring's definition."""
    cells = np.arange(n)
    return [(cells - 1) % n, (cells + 1) % n, cells]


def ring_values(model: SparsePOMDP, moves: list[np.ndarray], horizon: int) -> np.ndarray:
    """Q_H(a, s) = R(a, s) + γ V_{H-1}(move_a(s)), V_0 = 0, V_k = max_a Q_k: the
    deterministic problem's dynamic programme."""
    V = np.zeros(model.n_states)
    Q = np.zeros((3, model.n_states))
    for _ in range(horizon):
        Q = np.array([model.R[a] + model.discount * V[moves[a]] for a in range(3)])
        V = Q.max(axis=0)
    return Q


@pytest.fixture(scope="module")
def ring_file(tmp_path_factory: pytest.TempPathFactory) -> tuple[SparsePOMDP, Path, float]:
    """The ring, written once: (model, file, seconds the writing took)."""
    model = ring(N_STATES)
    path = tmp_path_factory.mktemp("ring") / "ring.POMDP"
    began = time.perf_counter()
    write_pomdp(model, path)
    return model, path, time.perf_counter() - began


def test_the_ring_file_is_small_and_reads_back_equal(
    ring_file: tuple[SparsePOMDP, Path, float],
) -> None:
    """The ring is what its definition says; its file has one line per non-zero entry
    (stay: `identity`, O: `uniform`), no row of 10^4 numbers; reading it sparse gives the
    same matrices, rewards and start."""
    model, path, seconds = ring_file
    for a, to in enumerate(moves()):
        assert (model.T[a] != sp.csr_array((np.ones(N_STATES), (np.arange(N_STATES), to)))).nnz == 0
    text = path.read_text()
    lines = text.splitlines()
    assert path.stat().st_size < 1_000_000 and seconds < 10
    assert max(len(line) for line in lines) < 100
    assert "T: stay\nidentity" in text and "O: *\nuniform" in text
    assert sum(line.startswith("T: ") for line in lines) == 2 * N_STATES + 1
    back = read_pomdp(path, sparse=True)
    assert (back.states, back.actions, back.observations) == (
        model.states,
        model.actions,
        model.observations,
    )
    for a in range(3):
        assert (back.T[a] != model.T[a]).nnz == 0 and back.T[a].nnz == N_STATES
        assert (back.O[a] != model.O[a]).nnz == 0
    assert np.array_equal(back.R, model.R) and np.array_equal(back.start, model.start)
    assert back.discount == model.discount


def test_the_grid_method_solves_the_ring_exactly(
    ring_file: tuple[SparsePOMDP, Path, float], solver_binary: Path
) -> None:
    """Seeded with the 2H + 1 corners within H steps of the start (and no more points),
    the grid's value at the start after H epochs is the dynamic programme's, exactly, and
    its vector's action is an optimal first move."""
    model, path, _ = ring_file
    Q = ring_values(model, moves(), HORIZON)
    truth = float(Q[:, 0].max())
    assert truth > 10.0  # the rewards near the start are reached
    corners = np.zeros((2 * HORIZON + 1, N_STATES))
    corners[np.arange(2 * HORIZON + 1), np.arange(-HORIZON, HORIZON + 1) % N_STATES] = 1.0
    solver = PomdpSolve(
        "grid",
        horizon=HORIZON,
        binary=solver_binary,
        controller=False,
        fg_beliefs=corners,
        fg_points=2 * HORIZON + 1,
    )
    began = time.perf_counter()
    solution = solver.solve(path)
    assert time.perf_counter() - began < 60
    vectors = solution.alpha.vectors
    at_start = vectors[:, 0]
    assert float(at_start.max()) == truth
    best = int(np.argmax(at_start))
    assert Q[solution.alpha.actions[best], 0] == truth
    # every seeded corner is worth at least what the plan through it earns, never more
    # than the optimum: the grid's vectors are values of plans
    for k in range(-HORIZON, HORIZON + 1):
        assert float(vectors[:, k % N_STATES].max()) <= Q[:, k % N_STATES].max() + 1e-9


def test_a_model_solves_alike_in_both_forms(solver_binary: Path) -> None:
    """tiger and the 4x3 maze, dense and sparse, by incprune and by the grid: the same
    .alpha and .pg text; the zero-reward trap check gives the same answer."""
    for dense in (tiger(), maze_4x3()):
        sparse = SparsePOMDP.from_dense(dense)
        assert _has_zero_closed_set(sparse) == _has_zero_closed_set(dense)
        for method in ("incprune", "grid"):
            solver = PomdpSolve(method, horizon=4, binary=solver_binary, controller=False)
            one, two = solver.solve(dense), solver.solve(sparse)
            assert one.files == two.files and one.files["alpha"]
