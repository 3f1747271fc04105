"""Learned behaviours: shortest paths (against a BFS written here), the near-tie
preference, determinism, explicit trajectories, and clear failures."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from atepomdp import layouts
from atepomdp.behaviours import QLearningConfig, learn_behaviours, q_learning
from atepomdp.errors import BehaviourError
from atepomdp.gridworld import Move
from atepomdp.layouts import Layout, load, parse

SHIFT = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}


def bfs(layout: Layout, source: tuple[int, int]) -> dict[tuple[int, int], int]:
    """Moves needed from `source` to every cell, by breadth-first search over the grid."""
    dist = {source: 0}
    queue = deque([source])
    while queue:
        r, c = queue.popleft()
        for dr, dc in SHIFT.values():
            nxt = (r + dr, c + dc)
            if 0 <= nxt[0] < layout.n_rows and 0 <= nxt[1] < layout.n_cols and nxt not in dist:
                dist[nxt] = dist[(r, c)] + 1
                queue.append(nxt)
    return dist


def walk(cell: tuple[int, int], label: str) -> tuple[int, int]:
    """One move by its label (moves on a shortest path never meet the edge)."""
    dr, dc = SHIFT.get(label, (0, 0))
    return (cell[0] + dr, cell[1] + dc)


@pytest.fixture(scope="module", params=layouts.names())
def learned(request: pytest.FixtureRequest):
    """Each shipped layout with its learned behaviours (default configuration)."""
    layout = load(request.param)
    return layout, learn_behaviours(layout)


def test_every_pair_is_there(learned) -> None:
    """A start has a trajectory to every object, an object to every other object."""
    layout, behaviours = learned
    for p in layout.perspectives():
        tasks = [t.task for t in behaviours.from_perspective(p)]
        assert tasks == sorted(g for g in layout.objects if g != p)
        for t in behaviours.from_perspective(p):
            assert t.perspective == p
            assert behaviours.of(p, t.task) is t
    starts, objects = len(layout.starts), len(layout.objects)
    assert len(behaviours) == starts * objects + objects * (objects - 1)


def test_every_trajectory_is_a_shortest_path_ending_in_collect(learned) -> None:
    """BFS distance = moves before `collect`; `collect` once, on the object's cell."""
    layout, behaviours = learned
    for t in behaviours:
        start = layout.cell_of(t.perspective)
        goal = layout.objects[t.task]
        labels = t.labels
        assert labels[-1] == "collect"
        assert "collect" not in labels[:-1]
        assert len(labels) - 1 == bfs(layout, start)[goal]
        cell = start
        for i, label in enumerate(labels):
            assert t.cells[i] == cell
            cell = walk(cell, label)
        assert cell == goal == t.end
        assert len(t) == len(t.cells) == len(t.moves)


def test_near_ties_go_to_the_preferred_move(learned) -> None:
    """At every step the move taken is the first of left, right, up, down that BFS says
    lies on a shortest path: horizontal first wherever horizontal is on one."""
    layout, behaviours = learned
    preference = ["left", "right", "up", "down"]
    for t in behaviours:
        to_goal = bfs(layout, layout.objects[t.task])
        for cell, label in zip(t.cells[:-1], t.labels[:-1], strict=True):
            on_shortest = [
                m
                for m in preference
                if walk(cell, m) in to_goal and to_goal[walk(cell, m)] == to_goal[cell] - 1
            ]
            assert label == on_shortest[0], (str(t), cell)


def test_sample_h_to_a() -> None:
    """The dissertation's one known trajectory (§3.5: left, left, up, up, collect)."""
    behaviours = learn_behaviours(load("sample"))
    assert behaviours.of("H", "A").labels == ["left", "left", "up", "up", "collect"]
    assert behaviours.of("H", "A").moves == (Move.LEFT, Move.LEFT, Move.UP, Move.UP, Move.COLLECT)


def test_other_preference_moves_vertically_first() -> None:
    """With preference up, down, left, right the same pair goes up first."""
    config = QLearningConfig(preference=(Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT))
    behaviours = learn_behaviours(load("sample"), config)
    assert behaviours.of("H", "A").labels == ["up", "up", "left", "left", "collect"]


def test_same_seed_same_bytes() -> None:
    """Two runs with one seed give byte-identical Q tables and equal behaviours."""
    config = QLearningConfig(seed=7)
    first = q_learning(5, 5, [12, 0], [0, 24], config)
    second = q_learning(5, 5, [12, 0], [0, 24], config)
    assert first.tobytes() == second.tobytes()
    other = q_learning(5, 5, [12, 0], [0, 24], QLearningConfig(seed=8))
    assert first.tobytes() != other.tobytes()  # the seed does reach the learning


def test_seeds_agree_on_trajectories() -> None:
    """Converged learning gives the same trajectories whatever the seed."""
    layout = load("7x7")
    a = learn_behaviours(layout, QLearningConfig(seed=1))
    b = learn_behaviours(layout, QLearningConfig(seed=2))
    assert [t.moves for t in a] == [t.moves for t in b]


def test_memoised_per_layout_and_config() -> None:
    """The same (layout, config) returns the same object; another config does not."""
    layout = load("5x5b")
    assert learn_behaviours(layout) is learn_behaviours(load("5x5b"))
    assert learn_behaviours(layout) is not learn_behaviours(layout, QLearningConfig(seed=3))


def test_q_values_match_the_analytic_optimum() -> None:
    """On a 1x4 corridor, converged Q equals the Bellman values worked out by hand."""
    config = QLearningConfig()
    q = q_learning(1, 4, [3], [0], config)[0]
    g = config.gamma
    value = [10.0, -1 + g * 10, -1 + g * (-1 + g * 10), -1 + g * (-1 + g * (-1 + g * 10))]
    # from cell 3 `left` reaches cell 2; from the goal `collect` earns +10
    assert q[0, int(Move.COLLECT)] == pytest.approx(10.0)
    for cell in (1, 2, 3):
        assert q[cell, int(Move.LEFT)] == pytest.approx(-1 + g * value[cell - 1])
    assert np.argmax(q[3]) == int(Move.LEFT)


def test_explicit_trajectory_overrides_learning() -> None:
    """A stated habit replaces the learned trajectory for its pair only."""
    text = "A...B\n.....\n..H..\n.....\nC...D\ntrajectory H A: up up left left collect\n"
    layout = parse(text, source="habit.txt")
    behaviours = learn_behaviours(layout)
    stated = behaviours.of("H", "A")
    assert stated.labels == ["up", "up", "left", "left", "collect"]
    assert stated.explicit
    assert stated.cells == ((2, 2), (1, 2), (0, 2), (0, 1), (0, 0))
    assert not behaviours.of("H", "B").explicit
    assert behaviours.of("H", "B").labels == ["right", "right", "up", "up", "collect"]


def test_not_converged_is_an_error() -> None:
    """One episode cannot learn the 7x7 layout; that is an error, not a bad trajectory."""
    with pytest.raises(BehaviourError, match="did not converge"):
        learn_behaviours(load("7x7"), QLearningConfig(episodes=1))


def test_unknown_perspective_and_task() -> None:
    """Asking for a pair that does not exist names what does."""
    behaviours = learn_behaviours(load("sample"))
    with pytest.raises(BehaviourError, match="no perspective 'Z'"):
        behaviours.from_perspective("Z")
    with pytest.raises(BehaviourError, match="no trajectory A -> A"):
        behaviours.of("A", "A")


@pytest.mark.parametrize(
    ("config", "words"),
    [
        (QLearningConfig(alpha=0.0), "alpha"),
        (QLearningConfig(gamma=1.0), "gamma"),
        (QLearningConfig(episodes=0), "episodes"),
        (QLearningConfig(epsilon=1.5), "epsilon"),
    ],
)
def test_bad_config(config: QLearningConfig, words: str) -> None:
    """Parameters Alg. 1 cannot work with are rejected by name."""
    with pytest.raises(BehaviourError, match=words):
        learn_behaviours(load("sample"), config)


def test_a_larger_user_grid_converges_by_default() -> None:
    """A 12x12 user layout (beyond the shipped sizes): the default episodes still give
    the preferred shortest paths (BFS lengths, horizontal first)."""
    rows = [["."] * 12 for _ in range(12)]
    rows[0][0], rows[11][11], rows[6][6] = "A", "B", "H"
    layout = parse("\n".join("".join(r) for r in rows), source="big.txt")
    behaviours = learn_behaviours(layout)
    assert behaviours.of("H", "A").labels == ["left"] * 6 + ["up"] * 6 + ["collect"]
    assert behaviours.of("H", "B").labels == ["right"] * 5 + ["down"] * 5 + ["collect"]
    assert behaviours.of("A", "B").labels == ["right"] * 11 + ["down"] * 11 + ["collect"]
    assert behaviours.of("B", "A").labels == ["left"] * 11 + ["up"] * 11 + ["collect"]
    assert len(behaviours.of("A", "B")) - 1 == bfs(layout, (0, 0))[(11, 11)]
