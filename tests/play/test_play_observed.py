"""Paths people took, counted from recordings, and the behaviours of the most frequent.

The participants here walk known ways (the vertical leg first, or the Q-learned path,
which goes horizontally first), so what `learn_paths` must find is worked out from the
grid's geometry, not from the recordings.
"""

from __future__ import annotations

import json

import pytest
from helpers import finish, play_walking, vertical_first

from atepomdp import layouts
from atepomdp.ate import build_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import AtepomdpError, ObservedBehavioursError
from atepomdp.play.observed import (
    OBSERVED_FORMAT,
    learn_paths,
    most_frequent_behaviours,
    paths_of,
    read_observed,
    write_observed,
)
from atepomdp.play.record import append_record, read_records
from atepomdp.play.session import PlaySession
from atepomdp.simulation.loop import SimulationConfig


def walked(record):
    """The (perspective, task) pairs the person completed, from its results."""
    place, pairs = record["start"], []
    for task in record["metrics"][0]["completed"].split(","):
        pairs.append((place, task))
        place = task
    return pairs


def test_the_paths_walked_are_counted_per_perspective_and_task(sample, tmp_path):
    layout, behaviours = sample
    upright, learned = tmp_path / "upright.jsonl", tmp_path / "learned.jsonl"
    play_walking(sample, upright, lambda p, t: vertical_first(layout, p, t), episodes=3, seed=1)
    play_walking(sample, learned, lambda p, t: behaviours.of(p, t).labels, episodes=2, seed=2)
    expected: dict = {}
    for path, way in (
        (upright, lambda p, t: vertical_first(layout, p, t)),
        (learned, lambda p, t: tuple(behaviours.of(p, t).labels)),
    ):
        for record in read_records(path):
            for pair in walked(record):
                counted = expected.setdefault(pair, {})
                counted[way(*pair)] = counted.get(way(*pair), 0) + 1
    records = read_records(upright) + read_records(learned)
    observed = learn_paths(records, [str(upright), str(learned)])
    assert observed.episodes == 5
    assert set(observed.counts) == set(expected)
    for pair, counted in expected.items():
        assert dict(observed.paths(*pair)) == counted
        distribution = observed.distribution(*pair)
        assert sum(p for _, p in distribution) == pytest.approx(1.0)
        total = sum(counted.values())
        for moves, probability in distribution:
            assert probability == counted[moves] / total
        counts = [c for _, c in observed.paths(*pair)]
        assert counts == sorted(counts, reverse=True)
    # H -> A: the vertical way (up, up, left, left) and the learned (left, left, up, up)
    assert ("H", "A") in expected


def test_paths_of_a_record_follow_warnings_and_idling(sample, tmp_path):
    layout, _ = sample
    path = tmp_path / "study.jsonl"
    play_walking(sample, path, lambda p, t: vertical_first(layout, p, t), episodes=6, team="random")
    records = read_records(path)
    assert any(r["metrics"][0]["collisions"] for r in records), "a warning interrupted a walk"
    for record in records:
        assert [(p, t) for p, t, _ in paths_of(record)] == walked(record)
        for p, t, moves in paths_of(record):
            assert moves == vertical_first(layout, p, t)


def test_the_behaviours_file_round_trips_and_says_what_it_holds(sample, tmp_path):
    _layout, behaviours = sample
    recording = tmp_path / "study.jsonl"
    play_walking(sample, recording, lambda p, t: behaviours.of(p, t).labels, episodes=2)
    observed = learn_paths(read_records(recording), [str(recording)])
    out = write_observed(tmp_path / "behaviours.json", observed)
    data = json.loads(out.read_text())
    assert data["format"] == OBSERVED_FORMAT and data["layout"] == "sample"
    assert data["recordings"] == [str(recording)] and data["episodes"] == 2
    for entry in data["behaviours"]:
        assert entry["total"] == sum(p["count"] for p in entry["paths"])
        for p in entry["paths"]:
            assert p["probability"] == p["count"] / entry["total"]
            assert p["moves"][-1] == "collect"
    back = read_observed(out)
    assert back.counts == observed.counts and back.layout == observed.layout


def test_models_are_built_of_the_most_frequent_path(sample, tmp_path):
    layout, behaviours = sample
    upright, learned = tmp_path / "upright.jsonl", tmp_path / "learned.jsonl"
    play_walking(sample, upright, lambda p, t: vertical_first(layout, p, t), episodes=3)
    play_walking(sample, learned, lambda p, t: behaviours.of(p, t).labels, episodes=1)
    records = read_records(upright) + read_records(learned)
    observed = learn_paths(records, [])
    made, q_learned = most_frequent_behaviours(observed, behaviours)
    assert set(q_learned) == {(t.perspective, t.task) for t in behaviours} - set(observed.counts)
    for trajectory in made:
        pair = (trajectory.perspective, trajectory.task)
        if pair in observed.counts:
            assert trajectory.labels == list(observed.most_frequent(*pair))
            assert trajectory.end == layout.objects[trajectory.task]
        else:
            assert trajectory == behaviours.of(*pair)
    # the same seed and episode meet the same pairs, so the vertical way wins 3 to 1
    assert made.of("H", "A").labels == list(vertical_first(layout, "H", "A"))
    model = build_ate_model(made, "H", "D")
    assert model.trajectory("H", "A").labels == list(vertical_first(layout, "H", "A"))


def test_recordings_of_two_layouts_are_refused(sample, tmp_path):
    _layout, behaviours = sample
    path = tmp_path / "study.jsonl"
    play_walking(sample, path, lambda p, t: behaviours.of(p, t).labels, episodes=1)
    other = layouts.load("two-starts")
    config = SimulationConfig(team="distance", episodes=1)
    session = PlaySession(other, config, learn_behaviours(other))
    finish(session)
    append_record(path, session.records[0])
    with pytest.raises(AtepomdpError, match="of one layout"):
        learn_paths(read_records(path), [str(path)])
    with pytest.raises(AtepomdpError, match="no episode"):
        learn_paths([], [])
    observed = learn_paths(read_records(path)[:1], [])
    with pytest.raises(AtepomdpError, match="not the layout"):
        most_frequent_behaviours(observed, learn_behaviours(other))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="x"), "not a behaviours file"),
        (lambda d: d["behaviours"][0]["paths"][0].update(moves=["jump"]), "unknown move"),
        (lambda d: d["behaviours"][0]["paths"][0].update(count=0), "at least 1"),
        (lambda d: d["behaviours"][0]["paths"][0].update(moves=["collect"]), "does not end"),
        (lambda d: d["behaviours"][0]["paths"].append({"moves": ["up"], "count": 1}), "not end"),
        (lambda d: d["behaviours"][0].update(task="Z"), "no pair"),
        (lambda d: d.pop("episodes"), "malformed"),
    ],
)
def test_a_bad_behaviours_file_is_named(sample, tmp_path, change, message):
    _layout, behaviours = sample
    recording = tmp_path / "study.jsonl"
    play_walking(sample, recording, lambda p, t: behaviours.of(p, t).labels, episodes=1)
    out = write_observed(tmp_path / "b.json", learn_paths(read_records(recording), []))
    data = json.loads(out.read_text())
    change(data)
    out.write_text(json.dumps(data))
    with pytest.raises(ObservedBehavioursError, match=message) as caught:
        read_observed(out)
    assert str(caught.value).startswith(f"{out}: ")
