"""The scaling study: a measurement's sizes are the models' own, a watched measurement is
stopped at its time and memory limits, and larger sizes are not tried after a size that
was stopped on every layout."""

from __future__ import annotations

import pandas as pd
import pytest

from atepomdp.ate.build import build_ate_model, build_full_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.experiment.studies import StudyStore, run_study
from atepomdp.experiment.studies.kinds import Task
from atepomdp.experiment.studies.scaling import ScalingStudy, layout_seed
from atepomdp.experiment.studies.store import read_results
from atepomdp.layouts.generator import random_layout


def test_a_small_ladder_measures_the_models_it_builds(tmp_path):
    study = ScalingStudy(ladder=((4, 3),), replicates=1, methods=("grid",), seed=2)
    run = run_study(study, StudyStore(tmp_path, study))
    assert run.ran == 2
    rows = read_results(tmp_path / "scaling.parquet")
    for row in rows.itertuples():
        layout = random_layout(row.side, row.side, row.objects, 1, seed=row.layout_seed)
        behaviours = learn_behaviours(layout)
        if row.models == "full":
            models = [build_full_ate_model(behaviours, "D")]
        else:
            models = [build_ate_model(behaviours, p, "D") for p in layout.perspectives()]
        sizes = [m.pomdp.n_states for m in models]
        assert (row.n_models, row.states, row.states_max) == (len(models), sum(sizes), max(sizes))
        assert row.outcome == "solved" and row.fits
        assert row.vectors >= row.n_models and row.seeds > 0
        assert row.seconds == pytest.approx(row.build_s + row.seeds_s + row.solve_s)
        assert 0 < row.peak_mb < study.memory_mb
    assert rows["layout_seed"].tolist() == [layout_seed(2, 4, 3, 0)] * 2
    assert rows["models"].tolist() == ["per-perspective", "full"]


def test_a_measurement_is_stopped_at_its_limits():
    task = Task(
        "t",
        {
            "side": 7,
            "objects": 6,
            "replicate": 0,
            "layout_seed": 1,
            "models": "full",
            "method": "grid",
        },
    )
    slow = ScalingStudy(time_limit=0.01, hard_limit=0.01).run(task).iloc[0]
    assert slow["outcome"] == "time" and not slow["fits"]
    assert slow["seconds"] >= 0.01 and slow["detail"] == "not done in 0.01 s"
    small = ScalingStudy(memory_mb=20).run(task).iloc[0]  # Python alone holds more
    assert small["outcome"] == "memory" and "over 20 MB" in small["detail"]
    assert small["peak_mb"] > 20


def _rows(study: ScalingStudy, outcomes: dict[int, str]) -> pd.DataFrame:
    """Finished rows: per side, both replicates with the given outcome (full, grid)."""
    frames = []
    for task in study.tasks():
        side = task.params["side"]
        if side in outcomes and (task.params["models"], task.params["method"]) == ("full", "grid"):
            frames.append(study._frame(task, {"outcome": outcomes[side], "seconds": 1.0}))
    return pd.concat(frames, ignore_index=True)


def test_larger_sizes_are_not_tried_after_a_stopped_size():
    study = ScalingStudy(ladder=((5, 4), (6, 5), (7, 6)), replicates=2, methods=("grid",))
    big = next(t for t in study.tasks() if t.params["side"] == 7 and t.params["models"] == "full")
    assert study.skip(big, _rows(study, {5: "solved", 6: "time"})) == (
        "stopped on every layout of side 6"
    )
    assert study.skip(big, _rows(study, {5: "solved", 6: "solved"})) is None
    mixed = _rows(study, {5: "solved", 6: "time"})
    mixed.loc[mixed.index[-1], "outcome"] = "solved"  # one replicate of side 6 solved
    assert study.skip(big, mixed) is None
    per = next(t for t in study.tasks() if t.params["side"] == 7 and t.params["models"] != "full")
    assert study.skip(per, _rows(study, {5: "time", 6: "time"})) is None  # another set
    row = study.skipped(big, "because").iloc[0]
    assert (row["outcome"], row["detail"], row["fits"]) == ("not tried", "because", False)
    # a size not solved still records the sizes of its models (built, not solved)
    assert row["n_models"] >= 1 and row["states"] > 6
