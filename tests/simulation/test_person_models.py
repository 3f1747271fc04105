"""Person models: named and combined, what each one draws, and the robust robot that
matches them."""

from __future__ import annotations

from collections import Counter, deque

import numpy as np
import pandas as pd
import pytest

from atepomdp import layouts
from atepomdp.ate.build import STAY
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import SimulationError
from atepomdp.gridworld import Move, step
from atepomdp.simulation import simulate
from atepomdp.simulation.loop import SimulationConfig, run_episode
from atepomdp.simulation.people import Person, PersonModel, noisy
from atepomdp.simulation.teammate import Robot
from atepomdp.simulation.world import Body, View, World


@pytest.mark.parametrize(
    ("text", "model", "name"),
    [
        ("learned", PersonModel(), "learned"),
        ("any-shortest", PersonModel(any_shortest=True), "any-shortest"),
        ("pauses:0.2", PersonModel(pause=0.2), "pauses:0.2"),
        ("detours:0.05+any-shortest", PersonModel(True, detour=0.05), "any-shortest+detours:0.05"),
        (
            "noisy-sensor:0.1+pauses:0.3",
            PersonModel(pause=0.3, noise=0.1),
            "pauses:0.3+noisy-sensor:0.1",
        ),
    ],
)
def test_person_models_parse_and_name_themselves(text, model, name):
    assert PersonModel.parse(text) == model
    assert model.name == name
    assert PersonModel.parse(name) == model


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("lazy", "unknown person model 'lazy'"),
        ("pauses", "unknown person model 'pauses'"),
        ("pauses:x", "must be a number in"),
        ("detours:1", "must be a number in"),
        ("pauses:0.1+pauses:0.2", "names pauses twice"),
    ],
)
def test_bad_person_models_are_refused_clearly(text, message):
    with pytest.raises(SimulationError, match=message):
        PersonModel.parse(text)


def _bfs(layout, start):
    """Moves from ``start`` to every cell (breadth-first)."""
    seen, queue = {start: 0}, deque([start])
    while queue:
        cell = queue.popleft()
        for move in (Move.UP, Move.DOWN, Move.LEFT, Move.RIGHT):
            nxt = step(cell, move, layout.n_rows, layout.n_cols)
            if nxt not in seen:
                seen[nxt] = seen[cell] + 1
                queue.append(nxt)
    return seen


def test_any_shortest_walks_bfs_shortest_paths_uniformly():
    layout = layouts.load("sample")
    behaviours = learn_behaviours(layout)
    person = Person("human", PersonModel(any_shortest=True))
    world = World(layout, behaviours, list(layout.tasks), arranged=False)
    body = Body("human", layout.cell_of("A"), "A")
    person.begin(world, body, np.random.default_rng(0), np.random.default_rng(1))
    drawn: Counter[tuple[Move, ...]] = Counter()
    draws = 7000
    for _ in range(draws):
        trajectory = person.path(world, "D")
        assert trajectory is not None
        drawn[trajectory.moves] += 1
        cell = trajectory.cells[0]
        for move in trajectory.moves[:-1]:
            cell = step(cell, move, layout.n_rows, layout.n_cols)
        assert cell == layout.objects["D"] and trajectory.moves[-1] is Move.COLLECT
        assert len(trajectory) - 1 == _bfs(layout, layout.cell_of("A"))[layout.objects["D"]]
    # A to D is 4 down and 4 right: C(8, 4) = 70 paths, each about 1/70 of the draws
    assert len(drawn) == 70
    expected = draws / 70
    chi2 = sum((n - expected) ** 2 / expected for n in drawn.values())
    assert chi2 < 120  # 69 degrees of freedom: beyond the 0.9999 quantile


class _Watcher(Robot):
    """A robot that only watches: every observation with the cells before and after."""

    def begin(self, world, body, rng):
        super().begin(world, body, rng)
        self.seen: list[tuple[str, tuple[int, int], tuple[int, int]]] = []

    def idle(self, view: View) -> bool:
        return False

    def think(self, view: View) -> str | None:
        if view.observation is not None:
            self.seen.append((view.observation, view.person_previous_cell, view.person_cell))
        return None


def _watch(model: str, episodes: int = 60) -> list[tuple[str, tuple[int, int], tuple[int, int]]]:
    layout = layouts.load("7x7")
    behaviours = learn_behaviours(layout)
    seen = []
    for e in range(episodes):
        team = [Person("human", PersonModel.parse(model)), _Watcher("robot")]
        world = World(layout, behaviours, list(layout.tasks), arranged=False)
        run_episode(world, team, "H", np.random.default_rng([5, e]), walks=(5, e))
        seen += team[1].seen
    return seen


def test_the_noisy_sensor_reports_a_wrong_move_at_its_rate():
    q = 0.2
    seen = _watch(f"noisy-sensor:{q}")
    moves = [(z, a, b) for z, a, b in seen if a != b]  # the person changed cell: a move
    wrong = sum(step(a, Move.parse(z), 7, 7) != b for z, a, b in moves)
    n = len(moves)
    assert n > 1000
    assert abs(wrong / n - q) < 3 * np.sqrt(q * (1 - q) / n)


def test_noisy_reports_another_move_uniformly_and_leaves_pauses_alone():
    rng = np.random.default_rng(3)
    reports = Counter(noisy("left", 0.5, rng) for _ in range(20000))
    assert abs(reports["left"] / 20000 - 0.5) < 0.015
    others = [reports[m.label] for m in Move if m.label != "left"]
    assert len(others) == 4 and max(others) - min(others) < 400
    assert noisy(STAY, 0.9, rng) == STAY and noisy(None, 0.9, rng) is None


def test_pauses_stand_still_at_their_rate_and_detours_still_finish():
    p = 0.25
    seen = _watch(f"pauses:{p}")
    stays = sum(z == STAY for z, _, _ in seen)
    assert all(a == b for z, a, b in seen if z == STAY)
    n = len(seen)
    assert abs(stays / n - p) < 3 * np.sqrt(p * (1 - p) / n)
    detours = _watch("detours:0.2", episodes=30)
    learned = _watch("learned", episodes=30)
    assert len(detours) > len(learned)  # every task is still done, on longer walks


def _without(frame: pd.DataFrame, *columns: str) -> pd.DataFrame:
    return frame.drop(columns=[c for c in columns if c in frame.columns])


@pytest.mark.parametrize(
    ("team", "belief", "order"),
    [
        ("ate-d", "partial", "random"),
        ("ate-d", "full", "arranged"),
        ("ate-s", "partial", "random"),
        ("ate-s", "full", "random"),
    ],
)
def test_robust_models_of_the_learned_person_give_the_dissertations_results(team, belief, order):
    config = SimulationConfig(team=team, belief=belief, order=order, episodes=8, seed=4)
    plain = simulate("5x5a", config)
    robust = simulate("5x5a", config, robust=True)
    assert robust["robust"].all() and (robust["person"] == "learned").all()
    pd.testing.assert_frame_equal(plain, _without(robust, "person", "robust"))


def test_the_learned_person_draws_nothing_new():
    config = SimulationConfig(team="distance", episodes=6, seed=2)
    assert simulate("sample", config).equals(simulate("sample", config, person="learned"))


def test_a_robust_robot_resets_less_on_a_person_who_walks_any_shortest_path():
    config = SimulationConfig(team="ate-d", episodes=10, seed=1, person="any-shortest")
    plain, robust = simulate("sample", config), simulate("sample", config, robust=True)
    assert plain["resets"].sum() > 0
    assert robust["resets"].sum() == 0  # every path it may walk is in its models
    assert robust["collisions"].sum() <= plain["collisions"].sum()


def test_robust_and_location_options_are_checked():
    with pytest.raises(SimulationError, match="per-perspective ATE teams"):
        SimulationConfig(team="distance", robust=True).check()
    with pytest.raises(SimulationError, match="per-perspective ATE teams"):
        SimulationConfig(team="ate-d-full", robust=True).check()
    with pytest.raises(SimulationError, match="need the learned person"):
        SimulationConfig(team="ate-d", location_observations=True, person="pauses:0.1").check()
