"""The studies of realistic people and of several people: their rows, and their
sections of the studies report."""

from __future__ import annotations

import pandas as pd
import pytest

from atepomdp.errors import ExperimentError
from atepomdp.experiment.studies import (
    PeopleStudy,
    RobustnessStudy,
    StudyStore,
    kinds,
    run_study,
)
from atepomdp.experiment.studies.store import read_results
from atepomdp.report.studies import write_studies_report

pytest.importorskip("pyarrow")


def test_both_kinds_are_registered():
    assert {"robustness", "people"} <= set(kinds())


def test_robustness_study_rows_and_report(tmp_path):
    study = RobustnessStudy(
        factors=("pauses", "noisy-sensor"), values=(0.0, 0.3), episodes=4, method="grid"
    )
    done = run_study(study, StudyStore(tmp_path, study))
    assert done.ran == 4
    rows = read_results(tmp_path / "robustness.parquet")
    assert list(rows.columns) == study.column_names()
    assert len(rows) == 4 * 2 * 4  # tasks x model sets x episodes
    metrics = ["indications", "correct", "collisions", "resets", "thinking", "total_time"]
    for factor in ("pauses", "noisy-sensor"):
        calm = rows[(rows["factor"] == factor) & (rows["value"] == 0.0)]
        single = calm[calm["models"] == "single"][metrics].reset_index(drop=True)
        robust = calm[calm["models"] == "robust"][metrics].reset_index(drop=True)
        pd.testing.assert_frame_equal(single, robust)  # nothing to be robust to
        assert (calm["correct"] == calm["indications"]).all()
    paused = rows[(rows["factor"] == "pauses") & (rows["value"] == 0.3)]
    by_models = paused.groupby("models")["resets"].sum()
    # the dissertation's model cannot explain a pause; the robust one has dwell states
    assert by_models["single"] > 0 and by_models["robust"] == 0
    report = write_studies_report(tmp_path).read_text()
    assert "## Realistic people: the single-trajectory model against the robust one" in report
    assert "![robustness](figures/robustness.png)" in report
    assert "What it shows: at noisy-sensor 0.3" in report
    assert (tmp_path / "figures" / "robustness.png").stat().st_size > 10_000


def test_people_study_rows_and_report(tmp_path):
    study = PeopleStudy(layouts=("sample",), people=(1, 2), episodes=3)
    run_study(study, StudyStore(tmp_path, study))
    rows = read_results(tmp_path / "people.parquet")
    assert list(rows.columns) == study.column_names()
    two = rows[rows["people"] == 2]
    assert set(two["team"]) == {"none", "random", "distance", "ate-d"}
    assert set(two[two["team"] == "ate-d"]["teammate"]) == {"human", "person2", "robot"}
    per_episode = rows.groupby(["people", "team", "episode"])["tasks"].sum()
    assert (per_episode == 4).all()
    report = write_studies_report(tmp_path).read_text()
    assert "## Several people and one robot" in report
    assert "![people](figures/people.png)" in report
    assert "What it shows: on sample with 2 people" in report


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: RobustnessStudy(factors=("sneezes",)), "unknown factor"),
        (lambda: RobustnessStudy(values=(1.5,)), "probability"),
        (lambda: PeopleStudy(teams=("ate-s",)), "does not run with several people"),
        (lambda: PeopleStudy(people=(0,)), "at least 1"),
    ],
)
def test_bad_study_parameters_are_refused(make, message):
    with pytest.raises(ExperimentError, match=message):
        make()
