"""The readings of the Distance rule and what the report says of them.

scripts/distance_readings.py runs every reading of the rule the text leaves open; the
shipped file of its numbers is read by the report. These tests check that the script's
robot under the reproduction's own reading plays exactly as the project's Distance robot
does, that the shipped file is what today's code gives (two readings run again), and
that the report's sentence names the right readings.
"""

from __future__ import annotations

import pandas as pd
import pytest
from helpers import load_script

from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.report.departures import (
    distance_readings,
    load_distance_readings,
    load_distance_readings_cells,
    load_distance_readings_placed,
)
from atepomdp.simulation import simulate
from atepomdp.simulation.metrics import EPISODE_COLUMNS

script = load_script("distance_readings")
COLUMNS = list(EPISODE_COLUMNS)


@pytest.mark.parametrize("order", ["random", "arranged"])
@pytest.mark.parametrize("name", ["sample", "5x5b", "7x7"])
def test_the_reproductions_reading_plays_as_the_distance_robot(name: str, order: str) -> None:
    (ours,) = [r for r in script.readings() if r.ours and r.order == order]
    seed = configuration_seed(0, Configuration(name, order, "distance"))
    theirs = simulate(name, team="distance", order=order, episodes=20, seed=seed)
    mine = script.simulate_reading(ours, name, 20, 0)
    pd.testing.assert_frame_equal(
        mine[COLUMNS].reset_index(drop=True), theirs[COLUMNS].reset_index(drop=True)
    )


def test_the_readings_differ_where_the_text_is_open() -> None:
    # on Sample every object is 4 moves from H: a Manhattan threshold of 5 infers one in
    # the person's thinking step, unless the distance must first shrink
    at_once = script.Reading("random", "manhattan", 5, "list", False, False)
    shrinking = script.Reading("random", "manhattan", 5, "list", True, False)
    quick = script.simulate_reading(at_once, "sample", 20, 0)
    slow = script.simulate_reading(shrinking, "sample", 20, 0)

    def thinking(frame: pd.DataFrame) -> float:
        return float(frame.loc[frame["teammate"] == "robot", "thinking"].mean())

    assert thinking(quick) < thinking(slow)


def test_the_file_has_every_reading_once_with_the_reproductions_marked() -> None:
    shipped = load_distance_readings()
    expected = list(script.readings())
    assert len(shipped) == len(expected)
    assert shipped["reading"].tolist() == [r.text() for r in expected]
    assert shipped.groupby("order")["ours_rule"].sum().to_dict() == {"arranged": 1, "random": 1}
    assert (shipped["sample_cells"] == 3).all() and (shipped["off_cells"] == 15).all()


@pytest.mark.slow
def test_two_shipped_readings_are_todays() -> None:
    shipped = load_distance_readings().set_index("reading")
    episodes = int(shipped["episodes"].iloc[0])
    chosen = [
        r
        for r in script.readings()
        if r.ours
        or (r.order, r.metric, r.threshold, r.shrinking) == ("arranged", "euclidean", 1.7, False)
    ]
    chosen = [r for r in chosen if r.order == "arranged"]
    summary, _ = script.score(episodes, 0, progress=False, only=chosen)
    for row in summary.itertuples(index=False):
        file = shipped.loc[row.reading]
        assert row.sample_within == file["sample_within"], row.reading
        assert row.off_within == file["off_within"], row.reading
        assert row.off_collisions == pytest.approx(file["off_collisions"], rel=1e-5), row.reading


def _readings(**changes: list[object]) -> pd.DataFrame:
    """A small readings file of arranged order: ours, one that keeps Sample, one that
    collides more and loses it."""
    frame = pd.DataFrame(
        dict(
            order=["arranged"] * 3,
            reading=["ours", "keeps", "collides"],
            ours_rule=[True, False, False],
            episodes=[200] * 3,
            sample_within=[3, 3, 1],
            sample_cells=[3] * 3,
            off_within=[3, 7, 5],
            off_cells=[15] * 3,
            off_collisions=[0.05, 1.0, 1.4],
        )
    )
    for column, values in changes.items():
        frame[column] = values
    return frame


def _cells() -> pd.DataFrame:
    """Two off-Sample Distance collision cells of arranged order, theirs 2 and 3."""
    return pd.DataFrame(
        dict(
            team=["distance"] * 2,
            order=["arranged"] * 2,
            layout=["5x5a", "6x6"],
            metric=["collisions"] * 2,
            theirs=[2.0, 3.0],
        )
    )


def test_the_sentence_names_the_best_reading_and_the_most_collisions() -> None:
    text = distance_readings("arranged", _readings(), _cells())
    assert "(3: the distance" in text
    assert "2 keep Sample's 3 cells within 2 SE" in text
    assert (
        "brings 7 of the 15 cells off Sample within 2 SE (keeps), this reproduction's own " in text
    )
    assert "reading 3 at these episodes, and no reading brings more." in text
    assert "collides 2.50 times per episode" in text
    assert "the most any reading gives is 1.40 (collides, Sample 1 of 3)" in text
    assert "among those that keep Sample 1.00" in text
    assert distance_readings("random", _readings(), _cells()) == ""
    wider = distance_readings("arranged", _readings(off_within=[3, 7, 9]), _cells())
    assert "; no reading brings more than 9 (collides, Sample 1 of 3)." in wider


def _per_placement() -> pd.DataFrame:
    """One reading's cells on two placements of one layout: the first brings 2 of 3
    within 2 SE and collides once, the second 1 of 3 and collides three times."""
    rows = []
    for placement, zs, collisions in (("P1", (0.5, 1.0, 3.0), 1.0), ("P2", (2.5, 0.1, 4.0), 3.0)):
        for metric, z in zip(("thinking", "total_time", "collisions"), zs, strict=True):
            ours = collisions if metric == "collisions" else 5.0
            rows.append(
                dict(
                    reading="R",
                    order="arranged",
                    layout="5x5a",
                    placement=placement,
                    metric=metric,
                    z=z,
                    ours=ours,
                )
            )
    return pd.DataFrame(rows)


def test_each_layout_takes_its_best_placement_and_names_the_one_colliding_most() -> None:
    (row,) = script.placed_summary(_per_placement(), 20).to_dict("records")
    assert (row["best_placement"], row["best_within"], row["best_collisions"]) == ("P1", 2, 1.0)
    assert (row["most_placement"], row["most_collisions"]) == ("P2", 3.0)
    assert row["placements"] == 2


def _ours_on(layout_text: str, name: str, order: str) -> pd.DataFrame:
    """The reproduction's reading's cells on one placement (rows of `fidelity_cells`)."""
    from atepomdp.report.data import load_dissertation_tables
    from atepomdp.report.fidelity import fidelity_cells

    fit = load_script("fit_layouts")
    (ours,) = [r for r in script.readings() if r.ours and r.order == order]
    layout = fit.Placement.from_grid(layout_text.split("/")).layout(name)
    cells = fidelity_cells(script.simulate_reading(ours, layout, 20, 0), load_dissertation_tables())
    return cells[cells["team"] == "distance"]


@pytest.mark.parametrize("order", ["random", "arranged"])
def test_the_shipped_placements_of_the_reproductions_reading_are_todays(order: str) -> None:
    placed = load_distance_readings_placed()
    (ours,) = [r for r in script.readings() if r.ours and r.order == order]
    row = placed[(placed["reading"] == ours.text()) & (placed["layout"] == "5x5c")].iloc[0]
    best = _ours_on(row["best_placement"], "5x5c", order)
    assert int((best["z"].abs() <= 2).sum()) == row["best_within"]
    collided = best.loc[best["metric"] == "collisions", "ours"].iloc[0]
    assert collided == pytest.approx(row["best_collisions"], rel=1e-5)
    most = _ours_on(row["most_placement"], "5x5c", order)
    collided = most.loc[most["metric"] == "collisions", "ours"].iloc[0]
    assert collided == pytest.approx(row["most_collisions"], rel=1e-5)


def test_the_placed_file_holds_only_readings_that_keep_sample() -> None:
    readings = load_distance_readings().set_index("reading")
    placed = load_distance_readings_placed()
    assert set(placed["layout"]) == set(script.OFF_SAMPLE)
    keeping = readings[readings["sample_within"] == readings["sample_cells"]]
    assert set(placed["reading"]) == set(keeping.index)
    assert (placed.groupby("reading").size() == len(script.OFF_SAMPLE)).all()
    assert (placed["best_within"] <= 3).all()


def test_the_sentence_tells_the_best_placements() -> None:
    placed = pd.DataFrame(
        dict(
            order=["arranged"] * 4,
            reading=["ours", "ours", "keeps", "keeps"],
            layout=["5x5a", "6x6"] * 2,
            episodes=[20] * 4,
            placements=[100] * 4,
            best_within=[1, 2, 3, 3],
            most_collisions=[0.5, 0.7, 1.0, 2.0],
        )
    )
    text = distance_readings("arranged", _readings(), _cells(), placed)
    assert "for each of the 2 readings that keep Sample, whichever of 100 placements" in text
    assert "the most is 6 of 15 (keeps), this reproduction's own reading 3." in text
    assert "is 1.50 per episode on average, against the dissertation's 2.50." in text


def test_the_placed_cells_agree_with_the_placed_readings() -> None:
    placed = load_distance_readings_placed()
    cells = load_distance_readings_cells()
    assert len(cells) == 2 * 3 * len(script.OFF_SAMPLE)
    for (order, layout), part in placed.groupby(["order", "layout"]):
        mine = cells[(cells["order"] == order) & (cells["layout"] == layout)]
        collided = mine[mine["metric"] == "collisions"].iloc[0]
        # every reading on every placement was counted, and the file's highest collisions
        # are those of the placement where some reading collides most
        assert (mine["runs"] == part["reading"].nunique() * part["placements"].iloc[0]).all()
        assert collided["high"] == pytest.approx(part["most_collisions"].max(), rel=1e-5)
        assert (mine["within"] <= mine["runs"]).all() and (mine["low"] <= mine["high"]).all()


def test_the_sentence_names_the_cells_no_reading_reaches() -> None:
    seen = pd.DataFrame(
        dict(
            order=["arranged"] * 3,
            table=["4.7", "4.11", "4.12"],
            metric=["collisions", "thinking", "total_time"],
            within=[0, 8, 900],
            runs=[2600] * 3,
            low=[0.0, 3.35, 24.0],
            high=[1.0, 11.75, 44.0],
            theirs=[2.1, 12.75, 32.3],
        )
    )
    text = distance_readings("arranged", _readings(), _cells(), placed_cells=seen)
    assert "on any of the placements (our range over them all): 4.7 Distance collisions " in text
    assert "0.00–1.00 against 2.10." in text
    assert "Fewer than 1 run in 100 brings these: 4.11 Distance thinking" in text
    assert "(8 of 2600 runs)." in text and "4.12" not in text
