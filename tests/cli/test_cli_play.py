"""`atepomdp play`: the server on loopback, its page and state, and one clear message for
every mistake (a busy port, an unknown layout or team, a record file it cannot write)."""

from __future__ import annotations

import signal
import socket
import urllib.request

import pytest
from helpers import PlayServerProcess, run_cli


def test_the_server_prints_its_address_and_serves_the_page_and_the_state(tmp_path):
    record = tmp_path / "study.jsonl"
    args = ["sample", "--team", "distance", "--episodes", "2", "--record", str(record)]
    with PlayServerProcess(args) as server:
        assert server.url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(server.url, timeout=30) as answer:
            page = answer.read().decode()
        assert "<svg" in page and "/state" in page
        assert "http" not in page.replace(server.url, "").split("<script>")[1].replace(
            "http://www.w3.org/2000/svg", ""
        )  # nothing is loaded from elsewhere
        state = server.request("/state")
        assert state["layout"]["name"] == "sample" and state["team"]["name"] == "distance"
        assert state["t"] == 0 and state["person"]["turn"] == "think"
        assert state["person"]["options"] == ["A", "B", "C", "D"]
        refused = server.request("/act", {"action": "up", "t": 0})
        assert refused["status"] == 400 and "select a task first" in refused["error"]
        assert server.request("/act", {"action": "B", "t": 0})["t"] == 1
        stale = server.request("/act", {"action": "B", "t": 0})
        assert stale["status"] == 400 and "step 0" in stale["error"]
        assert server.request("/nowhere")["status"] == 404
        server.kill(signal.SIGTERM)
        assert server.process.returncode == 143
    assert not record.exists()  # no episode finished


def test_a_busy_port_is_one_message(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code, out, err = run_cli(["play", "sample", "--team", "distance", "--port", str(port)])
    assert code == 1
    assert err == (
        f"Error: port {port} on 127.0.0.1 is in use: choose another with --port "
        "(0 picks a free one)\n"
    )
    assert "Traceback" not in err and out == ""


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["kitchen"], "'kitchen' is neither a layout file nor a shipped layout"),
        (["sample", "--team", "robot-x"], "'robot-x' is not one of"),
        (["sample", "--team", "none"], "'none' is not one of"),
        (["sample", "--team", "ate-s", "--order", "arranged"], "runs with --order random only"),
        (["sample", "--team", "distance", "--belief", "full"], "--belief applies to the ATE"),
    ],
)
def test_an_unknown_layout_or_team_is_one_message(args, message):
    code, out, err = run_cli(["play", *args])
    assert code in (1, 2)
    assert message in err and "Traceback" not in err and out == ""


def test_a_record_file_it_cannot_write_is_one_message(tmp_path):
    code, _, err = run_cli(["play", "sample", "--record", str(tmp_path)])
    assert (code, err) == (
        1,
        f"Error: cannot write {tmp_path}: it is a folder, not a recording file\n",
    )
    missing = tmp_path / "no" / "study.jsonl"
    code, _, err = run_cli(["play", "sample", "--record", str(missing)])
    assert code == 1 and err.startswith(f"Error: cannot write {missing}: its folder")
    notes = tmp_path / "notes.txt"
    notes.write_text("not a recording\n")
    code, _, err = run_cli(["play", "sample", "--record", str(notes)])
    assert code == 1 and err.startswith(f"Error: {notes}:1:1: not JSON")
    assert notes.read_text() == "not a recording\n"
