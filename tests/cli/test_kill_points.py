"""Killing the command at any point leaves nothing behind: no pomdp-solve, no pool worker,
no watcher still running, no temporary folder; Ctrl-C exits 130, SIGTERM 143, and a
killed `reproduce` resumes to a whole result.

Each run gets a working folder and a TMPDIR of its own under the test's folder, so every
process it starts (the solver runs in its scratch folder, the workers and the watcher in
the working folder) can be found by its current folder, whoever its parent is by then.
"""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import problem

# it kills runs at moments it chooses and waits for their processes: alone on the machine
pytestmark = pytest.mark.serial


def processes_under(folder: Path) -> list[str]:
    """The processes whose current folder lies in ``folder``: pid and command line."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cwd = os.readlink(entry / "cwd")
            command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            state = (entry / "stat").read_text().split()[2]
        except OSError:
            continue
        if state != "Z" and (cwd == str(folder) or cwd.startswith(f"{folder}/")):
            found.append(f"{entry.name}: {command}")
    return found


def _terminal_signals() -> None:
    """In the child, before it runs: Ctrl-C, SIGQUIT and SIGHUP at their defaults, as under
    a terminal. A suite started in the background (``nohup make test &``) would otherwise
    pass them on ignored, and Python keeps an ignored SIGINT ignored."""
    for number in (signal.SIGINT, signal.SIGQUIT, signal.SIGHUP):
        signal.signal(number, signal.SIG_DFL)


def start(args: list[str], root: Path) -> subprocess.Popen[str]:
    """`atepomdp ARGS` in ``root``/work with TMPDIR ``root``/tmp and a private cache."""
    (root / "work").mkdir(exist_ok=True)
    (root / "tmp").mkdir(exist_ok=True)
    env = {**os.environ, "TMPDIR": str(root / "tmp"), "ATEPOMDP_CACHE": str(root / "cache")}
    return subprocess.Popen(
        [sys.executable, "-m", "atepomdp", *args],
        cwd=root / "work",
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_terminal_signals,
    )


#: the name of the file CPython's first ``tempfile.gettempdir()`` opens in each candidate
#: folder to probe it (8 characters of its alphabet), writes ``blat`` to and unlinks: a
#: process killed between the open and the unlink leaves it (the program under SIGKILL,
#: or a pool worker its SIGTERM ends at once), and no handler can run then
PROBE = re.compile(r"[a-z0-9_]{8}")


def _probe_of_python(path: Path) -> bool:
    """Whether ``path`` is what a SIGKILL leaves of CPython's tempdir probe."""
    return bool(PROBE.fullmatch(path.name)) and path.is_file() and path.stat().st_size <= 4


def assert_nothing_left(root: Path, within: float = 20.0, killed: bool = False) -> None:
    """Within ``within`` seconds no process runs in ``root`` and TMPDIR is empty (after a
    run was ``killed``, but for CPython's own tempdir probe, which is then removed)."""
    deadline = time.monotonic() + within
    while True:
        running, left = processes_under(root), sorted(os.listdir(root / "tmp"))
        probes = [n for n in left if killed and _probe_of_python(root / "tmp" / n)]
        left = [n for n in left if n not in probes]
        if not running and not left:
            for name in probes:
                (root / "tmp" / name).unlink()
            return
        if time.monotonic() > deadline:
            pytest.fail(f"left behind: processes {running}, temporary files {left}")
        time.sleep(0.1)


EXPECTED = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=str)
def test_killing_solve(sig: signal.Signals, tmp_path: Path) -> None:
    """`atepomdp solve` of a model that runs for minutes, killed once the solver runs: the
    exit status of the signal, one line on stderr, no solver left, no scratch folder."""
    run = start(["solve", str(problem("maze-4x3")), "--out", str(tmp_path / "maze")], tmp_path)
    deadline = time.monotonic() + 30
    while not any("pomdp-solve" in p for p in processes_under(tmp_path)):
        assert run.poll() is None and time.monotonic() < deadline, run.communicate()
        time.sleep(0.05)
    time.sleep(0.3)
    run.send_signal(sig)
    _, err = run.communicate(timeout=30)
    assert run.returncode == EXPECTED[sig], err
    if sig != signal.SIGKILL:
        assert "Traceback" not in err
        assert err.strip().splitlines()[-1] == (
            "Interrupted." if sig == signal.SIGINT else "Terminated."
        )
    assert_nothing_left(tmp_path)
    assert not list(tmp_path.glob("maze.*"))


@pytest.mark.slow
def test_killing_reproduce_at_random_points(tmp_path: Path) -> None:
    """`atepomdp reproduce --layouts sample --episodes 2 --jobs 2`, killed by SIGINT,
    SIGTERM or SIGKILL at seeded random points: nothing is left running or in TMPDIR after
    each; a last run resumes to a whole result, with the same episodes as a run never
    killed, and no temporary file in the results folder."""
    args = ["reproduce", "--layouts", "sample", "--episodes", "2", "--collision-costs", "1"]
    args += ["--no-location-study", "--jobs", "2"]
    rng = random.Random(16)
    out = tmp_path / "out"
    for sig in (signal.SIGTERM, signal.SIGKILL, signal.SIGINT, signal.SIGKILL, signal.SIGTERM):
        run = start([*args, "--out", str(out)], tmp_path)
        time.sleep(rng.uniform(0.5, 6.0))
        if run.poll() is None:
            run.send_signal(sig)
        _, err = run.communicate(timeout=60)
        assert run.returncode in (0, EXPECTED[sig]), (sig, err)
        assert "Traceback" not in err, err
        assert_nothing_left(tmp_path, killed=run.returncode != 0)
    run = start([*args, "--out", str(out)], tmp_path)
    _, err = run.communicate(timeout=300)
    assert run.returncode == 0, err
    assert_nothing_left(tmp_path)
    temporaries = [p for p in out.rglob(".*") if p.name != ".reproduce.lock"]
    assert temporaries == []
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    run = start([*args, "--out", str(fresh / "out")], fresh)
    _, err = run.communicate(timeout=300)
    assert run.returncode == 0, err
    assert (out / "episodes.csv").read_bytes() == (fresh / "out" / "episodes.csv").read_bytes()
