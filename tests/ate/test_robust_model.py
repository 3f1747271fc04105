"""The robust ATE-POMDP builder: the dissertation's model when nothing is robust, and
beliefs over tasks that agree with brute force over the paths otherwise."""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.ate.beliefs import b_full, b_partial
from atepomdp.ate.build import STAY, build_ate_model, robust_ate_model
from atepomdp.ate.model import AteModel
from atepomdp.behaviours import learn_behaviours, path_distribution, shortest_paths
from atepomdp.errors import AteError, MoveError
from atepomdp.gridworld import Move, step
from atepomdp.pomdp.belief import DiscreteUpdater


def _same_pomdp(a: AteModel, b: AteModel) -> None:
    for field in ("states", "actions", "observations"):
        assert list(getattr(a.pomdp, field)) == list(getattr(b.pomdp, field))
    for field in ("T", "O", "R", "start"):
        assert np.array_equal(getattr(a.pomdp, field), getattr(b.pomdp, field)), field
    assert a.pomdp.header == b.pomdp.header


@pytest.mark.parametrize("name", ["sample", "5x5b", "7x7", "two-starts"])
def test_one_path_no_pauses_no_noise_is_the_dissertations_model(name):
    layout = layouts.load(name)
    behaviours = learn_behaviours(layout)
    paths = path_distribution(behaviours)
    for perspective in layout.perspectives():
        plain, robust = (
            build_ate_model(behaviours, perspective),
            robust_ate_model(layout, paths, perspective),
        )
        _same_pomdp(plain, robust)
        tasks = [t for t in layout.tasks if t != perspective][:3]
        _same_pomdp(
            build_ate_model(behaviours, perspective, "S", tasks=tasks),
            robust_ate_model(layout, paths, perspective, "S", tasks=tasks),
        )
        for k in range(4):
            assert np.array_equal(b_partial(plain, k), b_partial(robust, k))
        assert np.array_equal(b_full(plain), b_full(robust))


def _bfs_distance(layout, start, goal) -> int:
    """Moves from start to goal by breadth-first search over the grid."""
    seen, queue = {start: 0}, deque([start])
    while queue:
        cell = queue.popleft()
        for move in (Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT):
            nxt = step(cell, move, layout.n_rows, layout.n_cols)
            if nxt not in seen:
                seen[nxt] = seen[cell] + 1
                queue.append(nxt)
    return seen[goal]


def _bfs_count(layout, start, goal) -> int:
    """How many shortest paths lead from start to goal: counted over the BFS layers."""
    distance = _bfs_distance(layout, start, goal)
    ways = {start: 1}
    for _ in range(distance):
        nxt: dict = {}
        for cell, n in ways.items():
            for move in (Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT):
                to = step(cell, move, layout.n_rows, layout.n_cols)
                if to != cell:
                    nxt[to] = nxt.get(to, 0) + n
        ways = nxt
    return ways.get(goal, 0)


@pytest.mark.parametrize("name", ["sample", "7x7"])
def test_shortest_paths_are_every_bfs_shortest_path(name):
    layout = layouts.load(name)
    for perspective in layout.perspectives():
        start = layout.cell_of(perspective)
        for task in layout.tasks:
            if task == perspective:
                continue
            goal = layout.objects[task]
            paths = shortest_paths(layout, perspective, task)
            assert len(set(paths)) == len(paths) == _bfs_count(layout, start, goal)
            for moves in paths:
                cell = start
                for move in moves[:-1]:
                    cell = step(cell, move, layout.n_rows, layout.n_cols)
                assert moves[-1] is Move.COLLECT and cell == goal
                assert len(moves) - 1 == _bfs_distance(layout, start, goal)


def _brute_force(paths, observations, pause, noise, tasks):
    """P(task | observations) by summing over every path and every way of pausing."""
    weights = dict.fromkeys(tasks, 0.0)
    labels = [m.label for m in Move]
    for task in tasks:
        for moves, w in paths[task]:
            # the person's steps: a pause, or the next move of its path
            total = 0.0
            for stays in itertools.product([False, True], repeat=len(observations)):
                k, p = 0, w / len(tasks)
                for z, stay in zip(observations, stays, strict=True):
                    if stay:
                        p *= pause * (1.0 if z == STAY else 0.0)
                        continue
                    if k >= len(moves):
                        p = 0.0
                        break
                    seen = moves[k].label
                    k += 1
                    if z == STAY:
                        p = 0.0
                        break
                    p *= (1 - pause) * ((1 - noise) if z == seen else noise / (len(labels) - 1))
                total += p
            weights[task] += total
    norm = sum(weights.values())
    return {t: v / norm for t, v in weights.items()}


@pytest.mark.parametrize(("pause", "noise"), [(0.0, 0.0), (0.3, 0.0), (0.0, 0.2), (0.25, 0.15)])
def test_task_beliefs_match_brute_force_over_paths(pause, noise):
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    paths = path_distribution(behaviours, every_shortest=True)
    model = robust_ate_model(layout, paths, "H", pause=pause, noise=noise)
    rng = np.random.default_rng(7)
    per_task = {t: paths[("H", t)] for t in model.tasks}
    update = DiscreteUpdater(model.pomdp)
    for _ in range(12):
        task = model.tasks[int(rng.integers(len(model.tasks)))]
        options = per_task[task]
        moves = options[int(rng.integers(len(options)))][0]
        observations: list[str] = []
        b = b_partial(model, 0)
        k = 0
        while k < len(moves) and len(observations) < 6:
            if pause and rng.random() < pause:
                z = STAY
            else:
                z = moves[k].label
                k += 1
                if noise and rng.random() < noise:
                    z = [m.label for m in Move if m.label != z][int(rng.integers(4))]
            observations.append(z)
            if z not in model.pomdp.observations:
                break
            b = update.update(b, AteModel.WAIT, z)
            truth = _brute_force(per_task, observations, pause, noise, model.tasks)
            mass = model.task_mass(b)
            for t in model.tasks:
                assert mass[t] == pytest.approx(truth[t], abs=1e-9)


def test_every_shortest_path_model_is_small_and_solved_only_with_certainty():
    layout = layouts.load("sample")
    paths = path_distribution(learn_behaviours(layout), every_shortest=True)
    model = robust_ate_model(layout, paths, "A")
    # 70 paths from A to D, merged by their futures into far fewer states
    assert len(paths[("A", "D")]) == 70
    assert model.pomdp.n_states < 70
    # the least a state of a belief can hold: the rarest path's prefix, over the tasks
    m = (1 / 70) / len(model.tasks)
    wrong = model.pomdp.R[1:, :-1].min()
    # a task action wrong with that probability loses more than waiting to the horizon
    assert 100 * (1 - m) + m * wrong < -model.horizon


@pytest.mark.parametrize(
    ("paths", "message"),
    [
        ({("H", "A"): [((Move.LEFT,), 1.0)]}, "end with its only collect"),
        ({("H", "A"): [((Move.LEFT, Move.COLLECT), 0.5)]}, "sum to 0.5"),
        ({("H", "A"): [((Move.LEFT, Move.COLLECT), -1.0)]}, "positive"),
        ({("A", "B"): [((Move.RIGHT, Move.COLLECT), 1.0)]}, "no paths from H"),
    ],
)
def test_bad_paths_are_refused_clearly(paths, message):
    with pytest.raises(AteError, match=message):
        robust_ate_model(layouts.load("sample"), paths, "H")


def test_probabilities_out_of_range_are_refused():
    layout = layouts.load("sample")
    paths = path_distribution(learn_behaviours(layout))
    with pytest.raises(AteError, match="pause probability"):
        robust_ate_model(layout, paths, "H", pause=1.0)
    with pytest.raises(AteError, match="noise probability"):
        robust_ate_model(layout, paths, "H", noise=-0.1)


def test_paths_may_be_given_as_move_labels():
    layout = layouts.load("sample")
    paths = path_distribution(learn_behaviours(layout), every_shortest=True)
    labelled = {key: [([m.label for m in moves], w) for moves, w in v] for key, v in paths.items()}
    _same_pomdp(
        robust_ate_model(layout, paths, "H", pause=0.1),
        robust_ate_model(layout, labelled, "H", pause=0.1),
    )
    with pytest.raises(MoveError, match="unknown move 'jump'"):
        robust_ate_model(layout, {("H", "A"): [(["jump", "collect"], 1.0)]}, "H")
