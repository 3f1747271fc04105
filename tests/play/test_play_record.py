"""Play recordings: one whole line per finished episode, read back, replayed to the same
steps and results, and never a lost episode or a half line when the server is killed."""

from __future__ import annotations

import http.client
import json
import signal
import threading
import time

import pytest
from helpers import PlayServerProcess, record_session, toward

from atepomdp.errors import OutputError, RecordError
from atepomdp.play.record import (
    check_record_file,
    read_records,
    replay,
)


def _played(sample, path, episodes=2, team="distance", **options):
    """A session of ``episodes`` played to the end, recorded in ``path``."""
    return record_session(sample, path, episodes, team=team, **options)


def test_each_finished_episode_is_one_line_read_back_as_played(sample, tmp_path):
    path = tmp_path / "study.jsonl"
    session = _played(sample, path, episodes=3, seed=4)
    lines = path.read_text().splitlines()
    assert len(lines) == 3
    records = read_records(path)
    for number, (record, played) in enumerate(zip(records, session.records, strict=True), 1):
        assert record["_source"] == (str(path), number)
        assert {k: v for k, v in record.items() if k != "_source"} == played
        assert record["layout"] == "sample" and record["team"] == "distance"
        assert record["episode"] == number - 1 and record["seed"] == 4
        total = record["metrics"][0]["total_time"]
        assert len(record["steps"]) == total == record["steps"][-1]["t"]


def test_a_replay_gives_the_recorded_steps_and_results(sample, tmp_path):
    path = tmp_path / "study.jsonl"
    _played(sample, path, episodes=2, team="random", order="arranged", seed=3)
    for record in read_records(path):
        result = replay(record)
        assert result.same, result.differences
        assert result.rows == record["metrics"]
        assert [s.line for s in result.steps] == [s["trace"] for s in record["steps"]]


def test_a_replay_finds_a_changed_record(sample, tmp_path):
    path = tmp_path / "study.jsonl"
    _played(sample, path, episodes=1, team="random", order="arranged")
    record = read_records(path)[0]
    record["steps"][0]["trace"] = record["steps"][0]["trace"].replace("think", "thinks")
    record["metrics"][0]["thinking"] += 1
    result = replay(record)
    assert not result.same
    assert any(d.startswith("step 1:") for d in result.differences)
    assert any("results differ" in d for d in result.differences)
    record["steps"][1]["action"] = "collect"  # the person is not on its object in step 2
    with pytest.raises(RecordError, match="step 2: the person cannot 'collect'"):
        replay(record)


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ('{"format": "atepomdp-play/1"}\n', ":1", "lacks layout"),
        ("not json\n", ":1:1", "not JSON"),
        ('{"format": "other"}\n', ":1", "not a play record"),
        ("[1, 2]\n", ":1", "not a play record"),
        (None, ":2", "the last line is not whole"),
    ],
)
def test_a_bad_line_is_named_by_file_and_line(sample, tmp_path, text, where, message):
    path = tmp_path / "study.jsonl"
    if text is None:
        _played(sample, path, episodes=1)
        path.write_text(path.read_text() + '{"format": "atepomdp-pl')
    else:
        path.write_text(text)
    with pytest.raises(RecordError, match=message) as caught:
        read_records(path)
    assert str(caught.value).startswith(f"{path}{where}: ")


def test_the_record_file_is_checked_before_the_study_starts(sample, tmp_path):
    with pytest.raises(OutputError, match="it is a folder"):
        check_record_file(tmp_path)
    with pytest.raises(OutputError, match="does not exist"):
        check_record_file(tmp_path / "missing" / "study.jsonl")
    other = tmp_path / "notes.txt"
    other.write_text("my notes\n")
    with pytest.raises(RecordError, match="not JSON"):
        check_record_file(other)
    assert other.read_text() == "my notes\n"
    fresh = tmp_path / "study.jsonl"
    assert check_record_file(fresh) == fresh and not fresh.exists()
    assert list(tmp_path.iterdir()) == [other]  # the probe left nothing behind


def _step(server: PlayServerProcess, state: dict) -> None:
    """One step over HTTP: the first task offered, then `toward` its object."""
    person = state["person"]
    if person["turn"] != "act":
        action = person["options"][0]
    else:
        action = toward(person["cell"], state["layout"]["objects"][person["task"]])
    server.request("/act", {"action": action, "t": state["t"]})


def _play_episode(server: PlayServerProcess) -> None:
    """One whole episode over HTTP."""
    while not (state := server.request("/state"))["done"]:
        _step(server, state)


def _play_on(server: PlayServerProcess) -> None:
    """Episode after episode until the server is gone (killed between two requests, or in
    the middle of an answer)."""
    try:
        while True:
            _play_episode(server)
            server.request("/next", {})
    except (OSError, http.client.HTTPException):
        return


@pytest.mark.slow
def test_a_killed_server_keeps_every_finished_episode_and_no_half_line(tmp_path):
    path = tmp_path / "study.jsonl"
    args = ["sample", "--team", "distance", "--episodes", "1000", "--record", str(path)]
    with PlayServerProcess(args) as server:
        for _ in range(2):
            _play_episode(server)
            server.request("/next", {})
        _step(server, server.request("/state"))  # a third episode begun
        server.kill(signal.SIGKILL)
    records = read_records(path)
    assert [r["episode"] for r in records] == [0, 1]
    assert all(replay(r).same for r in records)
    # killed at any moment while episodes are played and written, the file holds whole
    # lines only, every finished episode it had before, and each replays as recorded
    seen = len(records)
    for seed, delay in ((1, 0.7), (2, 1.3), (3, 2.1)):
        with PlayServerProcess([*args, "--seed", str(seed)]) as server:
            player = threading.Thread(target=_play_on, args=(server,))
            player.start()
            time.sleep(delay)
            server.kill(signal.SIGKILL)
            player.join(timeout=60)
        text = path.read_text()
        assert text.endswith("\n")
        assert all(json.loads(line)["format"] == "atepomdp-play/1" for line in text.splitlines())
        records = read_records(path)
        assert len(records) >= seen
        assert records[-1]["seed"] in (seed, seed - 1, 0)
        seen = len(records)
    assert seen > 2, "some episodes finished while the servers ran"
    assert all(replay(r).same for r in records)
