"""`atepomdp simulate --people N --person MODEL [--robust]`."""

from __future__ import annotations

import pandas as pd
import pytest
from helpers import run_cli


def test_several_people_have_a_csv_row_each(tmp_path):
    out = tmp_path / "runs.csv"
    code, printed, err = run_cli(
        [
            "simulate",
            "sample",
            "--team",
            "distance",
            "--people",
            "2",
            "--episodes",
            "4",
            "--csv",
            str(out),
        ]
    )
    assert code == 0, err
    assert "Distance, 2 people: 4 episodes" in printed
    frame = pd.read_csv(out)
    assert len(frame) == 4 * 3
    assert list(frame[frame["episode"] == 0]["teammate"]) == ["human", "person2", "robot"]
    assert (frame.groupby("episode")["tasks"].sum() == 4).all()


def test_a_person_model_and_robust_models(tmp_path):
    out = tmp_path / "runs.csv"
    code, printed, err = run_cli(
        [
            "simulate",
            "sample",
            "--team",
            "ate-d",
            "--person",
            "any-shortest+pauses:0.1",
            "--robust",
            "--episodes",
            "3",
            "--csv",
            str(out),
        ]
    )
    assert code == 0, err
    assert "person any-shortest+pauses:0.1 (robust models)" in printed
    frame = pd.read_csv(out)
    assert (frame["person"] == "any-shortest+pauses:0.1").all() and frame["robust"].all()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--person", "sleepy"], "unknown person model 'sleepy'"),
        (["--person", "pauses:2"], "must be a number in"),
        (["--team", "random", "--robust"], "per-perspective ATE teams"),
        (["--team", "ate-s", "--people", "2"], "one person only"),
        (["--people", "0"], "0"),
    ],
)
def test_usage_errors(args, message):
    code, _out, err = run_cli(["simulate", "sample", "--episodes", "2", *args])
    assert code == 2
    assert message in err and "Traceback" not in err
