"""The experiment grid, its seeds, the resumable parallel runner and the cost sweep.

The simulation is replaced by a small fake defined here, whose numbers are a known
function of its seed, so the runner's properties (determinism across --jobs, resume,
atomic files) and eq. 4.1's arithmetic are tested on their own.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from atepomdp.errors import ExperimentError
from atepomdp.experiment.grid import (
    LAYOUTS,
    Configuration,
    configuration_seed,
    experiment_grid,
)
from atepomdp.experiment.runner import result_path, run_configurations, store_folder
from atepomdp.experiment.sweep import crossing_cost, equation_lines, simulated_curves, sweep_grid


def fake_simulate(config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
    """A stand-in simulation: random but seeded; the cost only adds c per collision."""
    rng = np.random.default_rng(seed)
    mates = {"none": ["human"], "human": ["human", "human2"]}.get(config.team, ["human", "robot"])
    rows = []
    for episode in range(episodes):
        collisions = 0 if config.team in ("none", "human") else int(rng.integers(0, 4))
        completion = int(rng.integers(10, 20))
        split = int(rng.integers(1, 4)) if len(mates) == 2 else 4
        for i, mate in enumerate(mates):
            tasks = split if i == 0 else 4 - split
            rows.append(
                dict(
                    episode=episode,
                    teammate=mate,
                    tasks=tasks,
                    thinking=tasks + i * collisions,
                    acting=int(rng.integers(5, 12)),
                    warning=(i == 0) * collisions,
                    total_time=completion + config.collision_cost * collisions,
                    collisions=collisions,
                    resets=0,
                    uncertain=0,
                )
            )
    return pd.DataFrame(rows)


def failing_after(allowed: set[str]):
    """A simulation that refuses every configuration not in `allowed` (an interruption)."""
    return _Refuser(frozenset(allowed))


class _Refuser:
    """Picklable: simulates the allowed keys, raises KeyboardInterrupt on any other."""

    def __init__(self, allowed: frozenset[str]) -> None:
        """Remember which configurations may run."""
        self.allowed = allowed

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """Simulate an allowed configuration, else stop as Ctrl-C would."""
        if config.key not in self.allowed:
            raise KeyboardInterrupt
        return fake_simulate(config, episodes, seed)


def no_simulation(config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
    """Fails the test if a configuration that should come from the store is simulated."""
    raise AssertionError(f"{config.key} was simulated again")


def test_grid_has_the_dissertations_columns() -> None:
    # tables 4.1/4.3–4.5/4.9/4.10 have 8 team groups, the arranged tables 6 (no S); the
    # full-model teams add 4 groups in random order and 2 (no S) in arranged order
    """The grid has the column groups of tables 4.1–4.12, then the full-model teams;
    S only in random order."""
    grid = experiment_grid()
    assert len(grid) == len(LAYOUTS) * ((8 + 4) + (6 + 2))
    arranged = [c for c in grid if c.order == "arranged"]
    assert not [c for c in arranged if c.team in ("ate-s", "ate-s-full")]
    sample_random = [c.group for c in grid if c.layout == "sample" and c.order == "random"]
    assert sample_random == [
        "none",
        "human",
        "random",
        "distance",
        "ate-d-partial",
        "ate-s-partial",
        "ate-d-full",
        "ate-s-full",
        "ate-d-full-partial",
        "ate-s-full-partial",
        "ate-d-full-full",
        "ate-s-full-full",
    ]
    dissertation = experiment_grid(teams=["none", "human", "random", "distance", "ate-d", "ate-s"])
    assert len(dissertation) == len(LAYOUTS) * (8 + 6)
    assert all(bool(c.belief) == c.team.startswith("ate") for c in grid)
    assert len({c.key for c in grid}) == len(grid)


def test_seeds_depend_on_layout_order_and_global_seed_only() -> None:
    """Seeds follow the global seed, layout and order; not grid position, team or cost."""
    grid = experiment_grid(["sample", "5x5a"])
    seeds = {c.key: configuration_seed(0, c) for c in grid}
    # every team of one table meets the same episodes; tables differ
    assert len(set(seeds.values())) == 4
    for c in grid:
        same_table = [d for d in grid if (d.layout, d.order) == (c.layout, c.order)]
        assert {seeds[d.key] for d in same_table} == {seeds[c.key]}
    reordered = experiment_grid(["5x5a", "sample"])
    assert {c.key: configuration_seed(0, c) for c in reordered} == seeds
    c = grid[3]
    assert configuration_seed(0, c) == configuration_seed(0, c.at_cost(7))
    assert configuration_seed(0, c) != configuration_seed(1, c)
    assert 0 <= configuration_seed(0, c) < 2**63


def _files(root: Path) -> dict[str, bytes]:
    """Every file under a folder with its bytes."""
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_same_seed_same_bytes_whatever_jobs(tmp_path: Path) -> None:
    """One process or two: the same frame and the same bytes on disk."""
    grid = experiment_grid(["sample"])
    one = run_configurations(
        grid, episodes=3, seed=5, store=tmp_path / "a", jobs=1, simulate=fake_simulate
    )
    two = run_configurations(
        grid, episodes=3, seed=5, store=tmp_path / "b", jobs=2, simulate=fake_simulate
    )
    pd.testing.assert_frame_equal(one, two)
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    other = run_configurations(
        grid, episodes=3, seed=6, store=tmp_path / "c", jobs=1, simulate=fake_simulate
    )
    assert not one["total_time"].equals(other["total_time"])
    # one row per episode and teammate, every configuration in grid order
    assert len(one) == 3 * sum(1 if c.team == "none" else 2 for c in grid)
    names = one["order"] + "/" + one["team"] + one["belief"]
    assert list(dict.fromkeys(names)) == [f"{c.order}/{c.team}{c.belief}" for c in grid]


def test_interrupted_run_resumes_without_redoing(tmp_path: Path) -> None:
    """After an interruption only the missing configurations run, and the result is as fresh."""
    grid = experiment_grid(["sample"], orders=["random"])
    store = store_folder(tmp_path, 2, 0)
    first = {c.key for c in grid[:3]}
    with pytest.raises(KeyboardInterrupt):
        run_configurations(grid, episodes=2, seed=0, store=store, simulate=failing_after(first))
    finished = sorted(p.relative_to(store).as_posix() for p in store.rglob("*.csv"))
    assert finished == sorted(f"{k}.csv" for k in first)
    assert not [p for p in store.rglob("*") if p.is_file() and not p.name.endswith(".csv")]
    seen: list[tuple[str, bool]] = []
    resumed = run_configurations(
        grid,
        episodes=2,
        seed=0,
        store=store,
        simulate=fake_simulate,
        on_done=lambda c, cached: seen.append((c.key, cached)),
    )
    assert [k for k, cached in seen if cached] == [c.key for c in grid[:3]]
    assert sorted(k for k, cached in seen if not cached) == sorted(c.key for c in grid[3:])
    fresh = run_configurations(
        grid, episodes=2, seed=0, store=tmp_path / "fresh", simulate=fake_simulate
    )
    pd.testing.assert_frame_equal(resumed, fresh)
    again = run_configurations(grid, episodes=2, seed=0, store=store, simulate=no_simulation)
    pd.testing.assert_frame_equal(again, fresh)


def test_parallel_interruption_keeps_finished_files(tmp_path: Path) -> None:
    """An interrupted parallel run leaves only whole result files."""
    grid = experiment_grid(["sample"], orders=["arranged"])
    store = tmp_path / "s"
    with pytest.raises(KeyboardInterrupt):
        run_configurations(
            grid, episodes=2, seed=0, store=store, jobs=2, simulate=failing_after({grid[0].key})
        )
    for path in store.rglob("*"):
        if path.is_file():
            assert path.suffix == ".csv"
            assert pd.read_csv(path).shape[0] > 0
    assert result_path(store, grid[-1]).exists() is False


def test_a_result_without_the_needed_columns_is_refused(tmp_path: Path) -> None:
    """A simulation frame without the columns the runner needs is a clear error."""

    def partial(config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        """The fake simulation without its `resets` column."""
        return fake_simulate(config, episodes, seed).drop(columns=["resets"])

    with pytest.raises(ExperimentError, match="resets"):
        run_configurations(
            experiment_grid(["sample"])[:1], episodes=1, seed=0, store=tmp_path, simulate=partial
        )


def test_equation_lines_are_completion_plus_cost_times_collisions() -> None:
    # two episodes at c0 = 1: totals 10 and 14 with 1 and 3 collisions
    # completion = mean(10-1, 14-3) = 10, slope = 2  ->  T(c) = 10 + 2c
    """Eq. 4.1 worked by hand on two episodes."""
    frame = pd.DataFrame(
        dict(
            layout="sample",
            order="random",
            team="random",
            belief="",
            collision_cost=1,
            episode=[0, 0, 1, 1],
            teammate=["human", "robot"] * 2,
            total_time=[10, 10, 14, 14],
            collisions=[1, 1, 3, 3],
        )
    )
    lines = equation_lines(frame, [0, 1, 5])
    assert lines["total_time"].tolist() == [10.0, 12.0, 20.0]
    assert lines["completion"].tolist() == [10.0] * 3


def test_crossing_cost() -> None:
    # a: 18 + 0c, b: 14.6 + 0.35c  ->  a better above c = 3.4 / 0.35
    """Where one eq. 4.1 line goes below another, worked by hand."""
    assert crossing_cost((18.0, 0.0), (14.6, 0.35)) == pytest.approx(3.4 / 0.35)
    assert crossing_cost((10.0, 1.0), (12.0, 0.5)) is None  # a better only below c = 4
    assert crossing_cost((10.0, 0.0), (12.0, 1.0)) == 0.0
    assert crossing_cost((12.0, 1.0), (12.0, 1.0)) is None


def test_sweep_resimulates_robot_teams_with_the_same_episodes(tmp_path: Path) -> None:
    """The sweep re-simulates robot teams only, with the c = 1 episodes' seeds."""
    base = experiment_grid(["sample"])
    costs = [0, 1, 2, 3]
    extra = sweep_grid(base, costs)
    robots = {"random", "distance", "ate-d", "ate-s", "ate-d-full", "ate-s-full"}
    assert {c.team for c in extra} == robots
    # robot-team groups: 6 + 4 full in random, 4 + 2 full in arranged order
    assert len(extra) == (10 + 6) * 3
    store = tmp_path / "s"
    results = run_configurations(base, episodes=4, seed=1, store=store, simulate=fake_simulate)
    sweep = run_configurations(extra, episodes=4, seed=1, store=store, simulate=fake_simulate)
    curves = simulated_curves(results, sweep, costs)
    lines = equation_lines(results, costs)
    # the fake adds exactly c per collision to the same episodes, so eq. 4.1 is exact
    merged = curves.merge(lines, on=["layout", "order", "team", "belief", "collision_cost"])
    assert len(merged) == len(curves) == 20 * len(costs)
    np.testing.assert_allclose(merged["total_time_x"], merged["total_time_y"])
    human = curves[curves["team"] == "human"]["total_time"]
    assert human.nunique() == 2  # one value per order: the cost cannot change Human


def test_appendix_b_counts_and_twins_by_hand() -> None:
    """AppendixB's totals and twin pairs on a hand-made table of four intentions."""
    from atepomdp.experiment.appendix_b import AppendixB, Intention, Outcome

    def row(start: str, task: str, moves: str, agnostic: str) -> Intention:
        """One intention: the start-agnostic column indicates `agnostic` after 2 waits."""
        outcomes = {
            "agnostic": Outcome(agnostic, 2),
            "per_start": Outcome(task, 1),
            "located": Outcome(task, 3),
        }
        return Intention(start, task, tuple(moves.split()), outcomes)

    table = AppendixB(
        intentions=[
            row("H1", "A", "left collect", "A"),
            row("H1", "B", "right collect", "B"),
            row("H2", "A", "up left collect", "A"),
            row("H2", "C", "left collect", "A"),  # H1 -> A's moves: the robot cannot tell
        ],
        method="grid",
        states={c: "1 states" for c in ("agnostic", "per_start", "located")},
        seconds={c: "0 s" for c in ("agnostic", "per_start", "located")},
    )
    assert table.correct("agnostic") == 3 and table.correct("per_start") == 4
    assert table.mean_waits("agnostic") == 2.0 and table.mean_waits("located") == 3.0
    twins = table.twins()
    assert [(a.start, a.task, b.start, b.task) for a, b in twins] == [("H1", "A", "H2", "C")]
    assert "at most 3/4" in table.explanation()
    lines = table.markdown()
    assert lines[-3].startswith("| **correct** |") and "**3/4**" in lines[-3]
    assert sum(line.startswith("| H") for line in lines) == 4
