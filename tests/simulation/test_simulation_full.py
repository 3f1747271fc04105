"""The full ATE-POMDP teams: one model of every perspective, no perspective oracle.

Sample (and one Two-Starts run) only, a few episodes each; the full models are solved by
the grid method at their run-time beliefs into a cache folder the module's tests share.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli, shipped_behaviours

from atepomdp import layouts
from atepomdp.ate.bank import FullAtePolicies
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.planning import grid
from atepomdp.behaviours import Behaviours, Trajectory
from atepomdp.errors import SimulationError
from atepomdp.gridworld import step
from atepomdp.simulation import loop, simulate
from atepomdp.simulation.loop import make_team, run_episode
from atepomdp.simulation.robots import FullAteRobot
from atepomdp.simulation.studies import true_task
from atepomdp.simulation.world import World

SUPPORTED = [
    ("ate-d-full", "partial", "random"),
    ("ate-d-full", "partial", "arranged"),
    ("ate-d-full", "full", "random"),
    ("ate-d-full", "full", "arranged"),
    ("ate-s-full", "partial", "random"),
    ("ate-s-full", "full", "random"),
]


@pytest.fixture(scope="module")
def solve(solver_binary, tmp_path_factory):
    """Grid solves through a cache shared by the module's tests."""
    cache = tmp_path_factory.mktemp("full-solutions")
    return grid(cache=cache, binary=str(solver_binary))


@pytest.fixture(scope="module")
def sample_banks(sample, solve):
    """Sample's layout, behaviours and one full-policy bank per variant."""
    layout, behaviours = sample
    banks = {f"{v}-full": FullAtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}
    return layout, behaviours, banks


def _run(sample_banks, team, belief, order, episodes=6, seed=0):
    """Simulate a full team on Sample with the module's banks."""
    layout, behaviours, banks = sample_banks
    return simulate(
        layout,
        team=team,
        belief=belief,
        order=order,
        episodes=episodes,
        seed=seed,
        behaviours=behaviours,
        policies=lambda key: banks[key],
    )


def _done(episode) -> list[str]:
    """Every task completed in one episode, by anyone, sorted."""
    return sorted(t for c in episode["completed"] if c for t in c.split(","))


@pytest.mark.parametrize(("team", "belief", "order"), SUPPORTED)
def test_full_teams_complete_every_task_once_without_resets(sample_banks, team, belief, order):
    """Every supported order and belief: each task done exactly once, resets 0."""
    layout = sample_banks[0]
    frame = _run(sample_banks, team, belief, order)
    for _, episode in frame.groupby("episode"):
        assert _done(episode) == layout.tasks
    assert (frame["resets"] == 0).all()
    assert (frame.loc[frame["teammate"] == "robot", "tasks"] > 0).any()


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_d_full_partial_never_collides_and_is_right_when_certain(sample_banks, order):
    """D with b_partial indicates the person's true task (from the world's claims)."""
    layout, behaviours, banks = sample_banks
    certain = 0
    for episode in range(8):
        team = make_team("ate-d-full", behaviours, "partial", policies=lambda k: banks[k])
        setup = np.random.default_rng([0, episode, 0])
        start = layout.start_names[int(setup.integers(len(layout.start_names)))]
        world = World(
            layout,
            behaviours,
            [str(x) for x in setup.permutation(layout.tasks)],
            arranged=order == "arranged",
        )
        run_episode(world, team, start, np.random.default_rng([0, episode, 1]))
        robot = team[1]
        assert isinstance(robot, FullAteRobot)
        assert sorted(world.completed) == layout.tasks
        assert not [e for e in world.events if e[2] == "collision"]
        assert robot.indications
        for t, task, _person, mass, seen in robot.indications:
            if mass == pytest.approx(1.0) and seen:
                certain += 1
                assert task == true_task(world, "human", t)
    assert certain > 0


@pytest.mark.parametrize(("team", "belief", "order"), SUPPORTED)
def test_the_perspective_oracle_is_never_read(sample_banks, team, belief, order, monkeypatch):
    """Poisoning the simulation's 'where the person started' leaves the full teams
    unchanged (the per-perspective ate-s, which resets to it on Sample, fails then)."""
    before = _run(sample_banks, team, belief, order, episodes=8).to_csv(index=False)
    real = loop._person_progress

    def poisoned(body, previous, acted):
        """The true progress k, but a perspective that exists nowhere."""
        _place, k = real(body, previous, acted)
        return "nowhere", k

    monkeypatch.setattr(loop, "_person_progress", poisoned)
    after = _run(sample_banks, team, belief, order, episodes=8).to_csv(index=False)
    assert after == before


@pytest.mark.parametrize("team", ["ate-d-full", "ate-s-full"])
def test_every_initial_belief_is_a_grid_seed(sample_banks, team, monkeypatch):
    """The robot starts only from beliefs the grid solve was seeded with (so it is exact)."""
    started: list[tuple[object, np.ndarray]] = []
    real = FullAteRobot._believe

    def recording(self, view, tasks, where):
        """Record every initial belief the robot sets."""
        ok = real(self, view, tasks, where)
        if ok:
            started.append((self.model, self.b.copy()))
        return ok

    monkeypatch.setattr(FullAteRobot, "_believe", recording)
    on_the_way = FullAteRobot._watch_the_way

    def watching(self, view):
        """Record every belief that the person is still on its way."""
        ok = on_the_way(self, view)
        if ok:
            started.append((self.model, self.b.copy()))
        return ok

    monkeypatch.setattr(FullAteRobot, "_watch_the_way", watching)
    for belief in ("partial", "full"):
        _run(sample_banks, team, belief, "random", episodes=8, seed=5)
    assert started
    seeds: dict[int, np.ndarray] = {}
    for model, b in started:
        rows = seeds.setdefault(id(model), runtime_beliefs(model))
        assert np.isclose(rows, b, atol=1e-12).all(axis=1).any()


def test_same_seed_gives_identical_frames(sample_banks):
    """Same seed, same frame; another seed, another one."""
    runs = [
        _run(sample_banks, "ate-s-full", "partial", "random", seed=3).to_csv(index=False)
        for _ in "ab"
    ]
    assert runs[0] == runs[1]
    other = _run(sample_banks, "ate-s-full", "partial", "random", seed=4).to_csv(index=False)
    assert other != runs[0]


def test_full_teams_run_on_two_starts(solve):
    """Two start cells: the robot starts from its own start cell and still completes."""
    layout = layouts.load("two-starts")
    behaviours = shipped_behaviours("two-starts")
    banks = {f"{v}-full": FullAtePolicies(behaviours, v, solve=solve) for v in ("D", "S")}
    for team in ("ate-d-full", "ate-s-full"):
        frame = simulate(
            layout,
            team=team,
            belief="partial",
            episodes=4,
            behaviours=behaviours,
            policies=lambda key: banks[key],
        )
        assert set(frame["start"]) <= set(layout.start_names)
        for _, episode in frame.groupby("episode"):
            assert _done(episode) == layout.tasks


def test_s_full_runs_in_random_order_only(sample_banks):
    """S (full) with an arranged order is a usage error, in the API and the CLI."""
    with pytest.raises(SimulationError, match="random order only"):
        _run(sample_banks, "ate-s-full", "partial", "arranged")
    code, out, err = run_cli(["simulate", "sample", "--team", "ate-s-full", "--order", "arranged"])
    assert code == 2
    assert "--team ate-s-full runs with --order random only" in err
    assert "Traceback" not in out + err


def _reversed_paths(behaviours: Behaviours) -> Behaviours:
    """The same objects reached by the moves of each trajectory in reverse order (then
    `collect`): shortest paths too, but not the ones the robot's models hold."""
    layout = behaviours.layout
    changed = {}
    for t in behaviours:
        moves = (*reversed(t.moves[:-1]), t.moves[-1])
        cells, cell = [], t.cells[0]
        for move in moves:
            cells.append(cell)
            cell = step(cell, move, layout.n_rows, layout.n_cols)
        changed[(t.perspective, t.task)] = Trajectory(t.perspective, t.task, moves, tuple(cells))
    return Behaviours(layout, behaviours.config, changed)


@pytest.mark.parametrize("team", ["ate-d-full", "ate-s-full"])
def test_a_person_off_the_modelled_behaviours_is_counted_as_a_reset(sample_banks, team):
    """The person walks other paths than the models hold: resets are counted, the robot
    widens its belief by itself and every task is still done exactly once."""
    layout, behaviours, banks = sample_banks
    walked = _reversed_paths(behaviours)
    assert any(walked.of(t.perspective, t.task).moves != t.moves for t in behaviours)
    resets = 0
    for episode in range(4):
        team_mates = make_team(team, behaviours, "partial", policies=lambda k: banks[k])
        setup = np.random.default_rng([0, episode, 0])
        world = World(layout, walked, [str(x) for x in setup.permutation(layout.tasks)], False)
        trace: list[str] = []
        rows = run_episode(world, team_mates, "H", np.random.default_rng([0, episode, 1]), 1, trace)
        assert sorted(world.completed) == layout.tasks
        resets += rows[0]["resets"]
        assert (rows[0]["resets"] > 0) == any("reset (" in line for line in trace)
    assert resets > 0
