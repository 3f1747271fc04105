"""`atepomdp learn` and `atepomdp build --behaviours`: recordings to a behaviours file of
observed paths, and ATE models of the most frequent path per (perspective, task)."""

from __future__ import annotations

import json

from helpers import run_cli

from atepomdp.formats import read_pomdp
from atepomdp.play.record import append_record
from atepomdp.play.session import PlaySession
from atepomdp.simulation.loop import SimulationConfig


def _upright(layout, place, task):
    (row, col), (goal_row, goal_col) = layout.cell_of(place), layout.objects[task]
    return (
        ["down" if goal_row > row else "up"] * abs(goal_row - row)
        + ["right" if goal_col > col else "left"] * abs(goal_col - col)
        + ["collect"]
    )


def _record(sample, path):
    """One episode whose person walks from H to its first task the vertical way."""
    layout, behaviours = sample
    config = SimulationConfig(team="distance", order="arranged", episodes=1, seed=0)
    session = PlaySession(layout, config, behaviours, on_record=lambda r: append_record(path, r))
    first = session.options()[0]
    session.act(first)
    for move in _upright(layout, "H", first):
        session.act(move)
    while not session.episode.done:
        options = session.options()
        if session.turn() == "act":
            body = session.participant.body
            moves = _upright(layout, body.place, body.task)
            session.act(moves[session.participant.body.progress])
        else:
            session.act(options[0])
    return first


def test_learn_then_build_makes_models_of_the_observed_paths(sample, tmp_path):
    layout, _ = sample
    recording = tmp_path / "study.jsonl"
    first = _record(sample, recording)
    out = tmp_path / "behaviours.json"
    code, text, err = run_cli(["learn", "--from", str(recording), "--out", str(out)])
    assert (code, err) == (0, "")
    path = " ".join(_upright(layout, "H", first))
    assert f"H -> {first}: 1 path(s) in 1 walk(s); most frequent (1/1): {path}" in text
    data = json.loads(out.read_text())
    entry = next(e for e in data["behaviours"] if (e["perspective"], e["task"]) == ("H", first))
    assert entry["paths"] == [{"moves": path.split(), "count": 1, "probability": 1.0}]
    models = tmp_path / "models"
    code, text, err = run_cli(["build", "sample", "--behaviours", str(out), "--out", str(models)])
    assert (code, err) == (0, "")
    manifest = json.loads((models / "manifest.json").read_text())
    assert manifest["behaviours"] == str(out)
    observed = {(e["perspective"], e["task"]) for e in data["behaviours"]}
    assert {tuple(p) for p in manifest["q_learned_pairs"]} == {
        (p, t) for p in layout.perspectives() for t in layout.tasks if t != p
    } - observed
    h = next(m for m in manifest["models"] if m["perspective"] == "H")
    assert read_pomdp(models / h["file"]).n_states > 0
    by_task = {t["task"]: t["moves"] for t in h["trajectories"]}
    assert by_task[first] == path.split()  # the observed way, not the Q-learned one
    assert by_task[first] != sample.behaviours.of("H", first).labels


def test_build_refuses_behaviours_of_another_layout(sample, tmp_path):
    recording = tmp_path / "study.jsonl"
    _record(sample, recording)
    out = tmp_path / "behaviours.json"
    assert run_cli(["learn", "--from", str(recording), "--out", str(out)])[0] == 0
    code, _, err = run_cli(
        ["build", "two-starts", "--behaviours", str(out), "--out", str(tmp_path / "m")]
    )
    assert code == 1 and "observed on layout 'sample'" in err and "Traceback" not in err


def test_learn_from_a_file_that_is_no_recording_is_one_message(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"format": "atepomdp-play/1"}\n')
    code, _, err = run_cli(["learn", "--from", str(bad), "--out", str(tmp_path / "b.json")])
    assert code == 1 and err.startswith(f"Error: {bad}:1: the record lacks layout")
    assert not (tmp_path / "b.json").exists()
