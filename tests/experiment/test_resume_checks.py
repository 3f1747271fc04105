"""Resuming trusts nothing unchecked: a stored result that is short, truncated, empty,
another configuration's or not numbers is simulated again (with a warning), a whole one
is resumed; a model file under OUT/models that is garbage or another model's is solved
again; a plan that asks for a float of episodes is refused."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from atepomdp.errors import ExperimentError, ResumeWarning
from atepomdp.experiment.grid import Configuration, experiment_grid
from atepomdp.experiment.reproduction import Plan, model_file_problems, run_reproduction
from atepomdp.experiment.runner import (
    RESULT_COLUMNS,
    check_result,
    result_path,
    run_configurations,
    teammates_of,
)

EPISODES = 3


class CountingSimulation:
    """A stand-in simulation, seeded, that counts the configurations it was asked for."""

    def __init__(self) -> None:
        self.asked: list[str] = []

    def __call__(self, config: Configuration, episodes: int, seed: int) -> pd.DataFrame:
        self.asked.append(config.key)
        rng = np.random.default_rng(seed)
        mates = ["human", "human2", "robot"][: teammates_of(config.team)]
        rows = [
            dict(
                episode=e,
                teammate=m,
                role="x",
                tasks=int(rng.integers(0, 4)),
                thinking=int(rng.integers(0, 9)),
                acting=int(rng.integers(5, 12)),
                warning=0,
                idle=0,
                total_time=int(rng.integers(10, 20)),
                collisions=int(rng.integers(0, 3)),
                resets=0,
                uncertain=0,
                completed="",
            )
            for e in range(episodes)
            for m in mates
        ]
        return pd.DataFrame(rows)


def configs() -> list[Configuration]:
    """A few of Sample's configurations: one of one person, of two, of a robot."""
    grid = experiment_grid(["sample"])
    return [next(c for c in grid if c.team == team) for team in ("none", "human", "distance")]


def first_run(store: Path) -> tuple[list[Configuration], pd.DataFrame]:
    """Every configuration simulated and stored once; the whole frame."""
    chosen = configs()
    frame = run_configurations(
        chosen, episodes=EPISODES, seed=0, store=store, simulate=CountingSimulation()
    )
    return chosen, frame


DAMAGE = {
    "one_row_short": lambda p: p.write_text("".join(p.read_text().splitlines(True)[:-1])),
    "truncated": lambda p: p.write_text(p.read_text()[: len(p.read_text()) // 2]),
    "empty": lambda p: p.write_text(""),
    "header_only": lambda p: p.write_text(p.read_text().splitlines(True)[0]),
    "binary": lambda p: p.write_bytes(b"\xff\xfe\x00\x01"),
    "not_numbers": lambda p: p.write_text(p.read_text().replace(",0,", ",x,", 1)),
    "other_team": lambda p: p.write_text(p.read_text().replace(",distance,", ",random,")),
    "an_extra_column": lambda p: p.write_text(
        "".join(line.rstrip("\n") + ",1\n" for line in p.read_text().splitlines(True))
    ),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_result_is_simulated_again(damage: str, tmp_path: Path) -> None:
    """The damaged file of the robot's configuration does not check: a warning names it,
    it alone is simulated again, and the frame is the first run's."""
    chosen, whole = first_run(tmp_path)
    path = result_path(tmp_path, chosen[2])
    DAMAGE[damage](path)
    assert check_result(path, chosen[2], EPISODES) != ""
    simulation = CountingSimulation()
    with pytest.warns(ResumeWarning, match=str(path.name)):
        again = run_configurations(
            chosen, episodes=EPISODES, seed=0, store=tmp_path, simulate=simulation
        )
    assert simulation.asked == [chosen[2].key]
    pd.testing.assert_frame_equal(again, whole)


def test_whole_results_are_resumed(tmp_path: Path) -> None:
    """Nothing damaged: nothing simulated, no warning, the same frame, every column."""
    chosen, whole = first_run(tmp_path)
    for config in chosen:
        assert check_result(result_path(tmp_path, config), config, EPISODES) == ""
    simulation = CountingSimulation()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = run_configurations(
            chosen, episodes=EPISODES, seed=0, store=tmp_path, simulate=simulation
        )
    assert simulation.asked == []
    assert tuple(again.columns) == RESULT_COLUMNS
    assert len(again) == EPISODES * (1 + 2 + 2)
    pd.testing.assert_frame_equal(again, whole)


def test_a_result_of_other_episodes_is_not_whole(tmp_path: Path) -> None:
    """A file holding 3 episodes checked for 4: the row count is named."""
    chosen, _ = first_run(tmp_path)
    why = check_result(result_path(tmp_path, chosen[1]), chosen[1], EPISODES + 1)
    assert "6 rows, not 4 episodes x 2 teammates" in why


@pytest.mark.parametrize("episodes", [1e9, 2.0, 0, True])
def test_a_plan_needs_whole_episodes(episodes: object, tmp_path: Path) -> None:
    """`episodes=1e9` (a float) was accepted and named a store folder `episodes1e9`."""
    with pytest.raises(ExperimentError, match="episodes must be a whole number"):
        Plan(out=tmp_path, layouts=("sample",), episodes=episodes)  # type: ignore[arg-type]


@pytest.mark.parametrize("budget", [float("inf"), float("nan"), 0.0, -1.0])
def test_a_plan_needs_a_finite_budget(budget: float, tmp_path: Path) -> None:
    """An infinite or NaN budget is refused, not turned into the grid method."""
    with pytest.raises(ExperimentError, match="solve budget"):
        Plan(out=tmp_path, layouts=("sample",), budget=budget)


def test_damaged_model_files_are_solved_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Sample's reproduction with a stand-in simulation; then one model's .alpha is
    garbage and another's .POMDP is a third model's text: the next run warns about both,
    solves them again, and every model's files check."""
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache"))
    plan = Plan(out=tmp_path / "out", layouts=("sample",), episodes=2, costs=(1,))
    plan = Plan(**{**plan.__dict__, "location_study": False})
    first = run_reproduction(plan, simulate=CountingSimulation())
    models = tmp_path / "out" / "models" / "sample"
    rows = first.solved.table.to_dict("records")
    assert all(model_file_problems(row, models) == "" for row in rows)
    garbage, swapped, donor = rows[0]["model"], rows[1]["model"], rows[2]["model"]
    (models / f"{garbage}.alpha").write_text("0\n1 2 3\n\n")
    (models / f"{swapped}.POMDP").write_text((models / f"{donor}.POMDP").read_text())
    with pytest.warns(ResumeWarning) as said:
        again = run_reproduction(plan, simulate=CountingSimulation())
    named = " ".join(str(w.message) for w in said)
    assert f"{garbage} " in named and f"{swapped} " in named
    assert all(model_file_problems(row, models) == "" for row in rows)
    assert again.solved.table["vectors"].tolist() == first.solved.table["vectors"].tolist()
