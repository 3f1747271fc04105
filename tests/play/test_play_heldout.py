"""The held-out comparison of the observed paths' model with the Q-learned one.

What a model makes of a task's moves is checked against the path sets it was built of:
with no pauses and no noise the robot is certain once the moves seen so far are the
beginning of paths of one task only, and lost once they begin no path at all.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from helpers import play_walking, run_cli, vertical_first

from atepomdp.ate.build import robust_ate_model
from atepomdp.behaviours import path_distribution, shortest_paths
from atepomdp.errors import AtepomdpError
from atepomdp.play.heldout import (
    COMPARISON_COLUMNS,
    compare_held_out,
    observed_distribution,
    split_records,
    summarise_comparison,
    watch,
)
from atepomdp.play.observed import learn_paths, paths_of
from atepomdp.play.record import read_records


def by_prefixes(paths: dict[str, list[tuple[str, ...]]], moves: tuple[str, ...]):
    """(certain after k moves or None, the task it is certain of, lost): the robot is
    certain when the moves seen begin the paths of one task only (before the last move),
    lost when they begin none."""
    for k in range(1, len(moves) + 1):
        tasks = {t for t, ways in paths.items() for w in ways if w[:k] == moves[:k]}
        if not tasks:
            return None, None, True
        if len(tasks) == 1 and k < len(moves):
            return k, tasks.pop(), False
    return None, None, False


@pytest.mark.parametrize("every_shortest", [False, True], ids=["q-learned", "every-shortest"])
def test_watching_a_task_is_certain_where_the_paths_part(sample, every_shortest):
    layout, behaviours = sample
    distribution = path_distribution(behaviours, every_shortest=every_shortest)
    rng = np.random.default_rng(5)
    for perspective in ("H", "A"):
        model = robust_ate_model(layout, distribution, perspective)
        paths = {
            t: [tuple(m.label for m in w) for w, _ in distribution[(perspective, t)]]
            for t in model.tasks
        }
        for task in model.tasks:
            ways = [tuple(m.label for m in w) for w in shortest_paths(layout, perspective, task)]
            for i in rng.choice(len(ways), size=min(4, len(ways)), replace=False):
                moves = ways[i]
                k, certain_of, lost = by_prefixes(paths, moves)
                seen = watch(model, task, moves)
                assert seen.lost == lost, (perspective, task, moves)
                assert seen.indicated == (k is not None)
                if k is not None:
                    assert seen.thinking == k and seen.right == (certain_of == task)
                else:
                    assert math.isnan(seen.thinking) and not seen.right


def test_split_keeps_the_order_and_refuses_what_cannot_be_split():
    records = [{"n": i} for i in range(10)]
    learn, held = split_records(records, 0.25)
    assert [r["n"] for r in learn] == list(range(7)) and [r["n"] for r in held] == [7, 8, 9]
    assert len(split_records(records, 0.01)[1]) == 1
    with pytest.raises(AtepomdpError, match="record at least two"):
        split_records(records[:1], 0.5)
    with pytest.raises(AtepomdpError, match="between 0 and 1"):
        split_records(records, 1.0)


def test_observed_paths_fall_back_to_the_q_learned_trajectory(sample, tmp_path):
    layout, behaviours = sample
    recording = tmp_path / "walks.jsonl"
    play_walking(sample, recording, lambda p, t: vertical_first(layout, p, t), episodes=2)
    observed = learn_paths(read_records(recording), [str(recording)])
    distribution, fallback = observed_distribution(observed, behaviours)
    assert set(distribution) == {(t.perspective, t.task) for t in behaviours}
    for pair, paths in distribution.items():
        assert sum(p for _, p in paths) == pytest.approx(1.0)
        if pair in observed.counts:
            assert [w for w, _ in paths] == [vertical_first(layout, *pair)]
        else:
            assert pair in fallback
            assert paths == [(tuple(behaviours.of(*pair).labels), 1.0)]


def test_a_person_who_walks_as_before_is_never_lost_to_the_observed_model(sample, tmp_path):
    """Participants who always walk the vertical leg first: on held-out episodes the model
    of their observed paths explains every move of a task whose pair it saw and is
    certain only of the true task; both models' rows are what their path sets say."""
    layout, behaviours = sample
    recording = tmp_path / "walks.jsonl"
    play_walking(sample, recording, lambda p, t: vertical_first(layout, p, t), episodes=8)
    learn, held = split_records(read_records(recording), 0.25)
    observed = learn_paths(learn, [str(recording)])
    frame = compare_held_out(behaviours, observed, held)
    assert tuple(frame.columns) == COMPARISON_COLUMNS
    segments = [s for r in held for s in paths_of(r)]
    assert len(frame) == 2 * len(segments)
    mine = frame[frame["model"] == "observed"].reset_index(drop=True)
    seen = np.array([(p, t) in observed.counts for p, t, _ in segments])
    assert seen.any() and not mine.loc[seen, "lost"].any()
    assert (mine["right"] == mine["indicated"]).all()
    sets = {
        "q-learned": path_distribution(behaviours),
        "observed": observed_distribution(observed, behaviours)[0],
    }
    for name, distribution in sets.items():
        rows = frame[frame["model"] == name].reset_index(drop=True)
        for (perspective, task, moves), row in zip(segments, rows.to_dict("records"), strict=True):
            paths = {
                t: [tuple(m if isinstance(m, str) else m.label for m in w) for w, _ in ways]
                for (p, t), ways in distribution.items()
                if p == perspective
            }
            k, certain_of, lost = by_prefixes(paths, moves)
            assert (row["lost"], row["indicated"]) == (lost, k is not None), (name, moves)
            assert row["right"] == (certain_of == task)
    summary = summarise_comparison(frame).set_index("model")
    assert summary.loc["observed", "lost"] <= summary.loc["q-learned", "lost"]
    assert summary.loc["observed", "segments"] == len(segments)


def test_learn_held_out_prints_and_writes_the_comparison(sample, tmp_path):
    layout, _ = sample
    recording = tmp_path / "walks.jsonl"
    play_walking(sample, recording, lambda p, t: vertical_first(layout, p, t), episodes=4)
    out, rows = tmp_path / "b.json", tmp_path / "cmp.csv"
    code, printed, err = run_cli(
        ["learn", "--from", str(recording), "--out", str(out), "--held-out", "0.5",
         "--comparison", str(rows)]
    )  # fmt: skip
    assert code == 0, err
    assert "held out: 2 episode(s), learned from 2" in printed
    assert any(line.startswith("observed") for line in printed.splitlines())
    frame = pd.read_csv(rows)
    held = read_records(recording)[2:]
    assert len(frame) == 2 * sum(len(paths_of(r)) for r in held)
    code, _, err = run_cli(
        ["learn", "--from", str(recording), "--out", str(out), "--comparison", str(rows)]
    )
    assert code == 2 and "--comparison needs --held-out" in err


def test_build_robust_models_of_the_observed_paths(sample, tmp_path):
    layout, _ = sample
    recording = tmp_path / "walks.jsonl"
    play_walking(sample, recording, lambda p, t: vertical_first(layout, p, t), episodes=2)
    out = tmp_path / "b.json"
    assert run_cli(["learn", "--from", str(recording), "--out", str(out)])[0] == 0
    code, printed, err = run_cli(
        ["build", "sample", "--behaviours", str(out), "--robust", "--out", str(tmp_path / "m")]
    )
    assert code == 0, err
    assert "every observed path for" in printed
    files = sorted(p.name for p in (tmp_path / "m").glob("*.POMDP"))
    assert files == [f"sample-D-{p}-robust.POMDP" for p in sorted(layout.perspectives())]
    code, _, err = run_cli(["build", "sample", "--robust", "--full", "--out", str(tmp_path)])
    assert code == 2 and "--robust" in err


def test_every_pair_of_perspective_and_task_is_compared_once(sample, tmp_path):
    """Each held-out task appears once per model."""
    layout, _ = sample
    recording = tmp_path / "walks.jsonl"
    play_walking(sample, recording, lambda p, t: vertical_first(layout, p, t), episodes=3)
    records = read_records(recording)
    learn, held = split_records(records, 0.4)
    frame = compare_held_out(sample[1], learn_paths(learn, ["x"]), held)
    counts = frame.groupby(["episode", "perspective", "task"])["model"].apply(sorted)
    assert all(models == sorted(["q-learned", "observed"]) for models in counts)
