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
from atepomdp.report.departures import distance_readings, load_distance_readings
from atepomdp.simulation import simulate

script = load_script("distance_readings")
COLUMNS = [
    "episode",
    "teammate",
    "tasks",
    "thinking",
    "acting",
    "warning",
    "total_time",
    "collisions",
]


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
