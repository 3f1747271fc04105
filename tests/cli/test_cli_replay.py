"""`atepomdp replay FILE`: every recorded episode run again, its steps and results printed,
and a failure (exit 1) when the recording and the simulation disagree."""

from __future__ import annotations

import json

from helpers import record_session, run_cli


def _record(sample, path, episodes=2):
    return record_session(sample, path, episodes, team="random", order="arranged", seed=5)


def test_replay_prints_each_episode_and_its_results_as_recorded(sample, tmp_path):
    path = tmp_path / "study.jsonl"
    session = _record(sample, path)
    code, out, err = run_cli(["replay", str(path)])
    assert (code, err) == (0, "")
    assert out.count("replayed: the same steps and results as recorded") == 2
    assert out.rstrip().endswith("2 episode(s) replayed, every one as recorded")
    for record in session.records:
        for step in record["steps"]:
            assert step["trace"] + "\n" in out
        for row in record["metrics"]:
            printed = [
                line.split() for line in out.splitlines() if line.startswith(row["teammate"])
            ]
            assert [
                str(row[c])
                for c in ("tasks", "thinking", "acting", "warning", "idle", "total_time")
            ] in [p[1:7] for p in printed]
    code, out, _ = run_cli(["replay", str(path), "--episode", "1", "--no-steps"])
    assert code == 0 and out.count("== ") == 1 and f"{path}:2:" in out


def test_replay_fails_when_the_recording_differs(sample, tmp_path):
    path = tmp_path / "study.jsonl"
    _record(sample, path, episodes=1)
    record = json.loads(path.read_text())
    record["metrics"][1]["acting"] += 1
    path.write_text(json.dumps(record) + "\n")
    code, out, err = run_cli(["replay", str(path)])
    assert code == 1
    assert "DIFFERS: the results differ" in out
    assert err == f"Error: 1 episode(s) replay differently: {path}:1\n"


def test_replay_of_a_missing_or_empty_recording_is_one_message(tmp_path):
    code, _, err = run_cli(["replay", str(tmp_path / "none.jsonl")])
    assert (code, err) == (1, f"Error: {tmp_path / 'none.jsonl'}: no such recording\n")
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    code, _, err = run_cli(["replay", str(empty)])
    assert (code, err) == (1, f"Error: {empty}: no episode recorded\n")
