"""`atepomdp simulate`: the summary, the per-episode CSV, the trace, and usage errors."""

from __future__ import annotations

import pandas as pd
import pytest
from helpers import run_cli

REQUIRED = [
    "episode",
    "teammate",
    "tasks",
    "thinking",
    "acting",
    "warning",
    "total_time",
    "collisions",
    "resets",
]


def test_summary_and_csv(tmp_path):
    out = tmp_path / "runs.csv"
    code, printed, err = run_cli(
        ["simulate", "sample", "--team", "human", "--episodes", "5", "--csv", str(out)]
    )
    assert code == 0, err
    assert "sample, random order, Human: 5 episodes" in printed
    for metric in ("Tasks Completed", "Thinking Time", "Acting Time", "Total Time", "Collisions"):
        assert metric in printed
    frame = pd.read_csv(out)
    assert len(frame) == 5 * 2
    assert set(REQUIRED) <= set(frame.columns)
    assert sorted(frame["teammate"].unique()) == ["human", "human2"]
    assert (frame["tasks"] == 2).all()


def test_trace_prints_every_step_of_the_first_episode():
    code, out, err = run_cli(
        ["simulate", "sample", "--team", "random", "--episodes", "2", "--trace"]
    )
    assert code == 0, err
    lines = [line for line in out.splitlines() if "|" in line]
    assert lines[0].lstrip().startswith("1 | human: think -> ")
    total = int(out.split("total time ")[1].split(",")[0])
    assert len(lines) == total  # one line per step, up to the last completion


def test_same_seed_same_csv(tmp_path):
    paths = [tmp_path / "a.csv", tmp_path / "b.csv"]
    for path in paths:
        args = ["simulate", "sample", "--team", "distance", "--seed", "4", "--csv", str(path)]
        assert run_cli(args)[0] == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--team", "ate-s", "--order", "arranged"], "random only"),
        (["--team", "none", "--belief", "full"], "ATE teams only"),
        (["--team", "telepath"], "Invalid value for '--team'"),
        (["--episodes", "0"], "Invalid value for '--episodes'"),
    ],
)
def test_usage_errors_exit_2_with_the_reason(args, message):
    code, _, err = run_cli(["simulate", "sample", *args])
    assert code == 2
    assert message in err


def test_unknown_layout_is_a_message_not_a_traceback():
    code, _, err = run_cli(["simulate", "no-such-layout"])
    assert code == 2  # a usage error, as in every command taking LAYOUT
    assert "'no-such-layout' is neither a layout file nor a shipped layout" in err
    assert "sample" in err and "Traceback" not in err
