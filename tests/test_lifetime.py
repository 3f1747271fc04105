"""A process of the package leaves nothing behind however it ends: its temporary folders
and child processes go when it is killed outright (the watcher), its pool workers die with
it, a pool left by an exception stops its workers at once, and more jobs than cores are
capped with a warning."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from atepomdp import _lifetime

# it kills processes and times how soon their workers go: alone on the machine
pytestmark = pytest.mark.serial


def alive(pid: int) -> bool:
    """Whether a process runs (a zombie does not count)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except OSError:
        return False
    return state != "Z"


def wait_until(condition, within: float = 10.0) -> bool:
    """Poll ``condition`` until it holds or ``within`` seconds pass; whether it held."""
    deadline = time.monotonic() + within
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def start_python(code: str, tmp_path: Path) -> tuple[subprocess.Popen[str], list[str]]:
    """Run ``code`` in a fresh Python; the process and the lines it printed before READY."""
    script = tmp_path / "child.py"
    script.write_text(textwrap.dedent(code))
    process = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, text=True, cwd=tmp_path
    )
    lines = []
    assert process.stdout is not None
    for line in process.stdout:
        if line.strip() == "READY":
            break
        lines.append(line.strip())
    return process, lines


def reap(process: subprocess.Popen[str]) -> None:
    """Wait for the killed process and close the pipe it printed to."""
    process.wait(timeout=10)
    assert process.stdout is not None
    process.stdout.close()


def test_sigkill_leaves_no_folder_and_no_child(tmp_path: Path) -> None:
    """A process holding a temporary folder and a child is killed with SIGKILL, which
    runs none of its code: the watcher removes the folder and kills the child."""
    process, (folder, child) = start_python(
        f"""
        import subprocess, sys, time
        sys.path.insert(0, {str(Path(_lifetime.__file__).parents[1])!r})
        from atepomdp import _lifetime
        with _lifetime.temporary_folder("lifetime-test-", dir={str(tmp_path)!r}) as folder:
            (folder / "big").write_bytes(b"x" * 100000)
            sleeper = subprocess.Popen(["sleep", "600"])
            _lifetime.track_child(sleeper)
            print(folder, sleeper.pid, sep="\\n", flush=True)
            print("READY", flush=True)
            time.sleep(600)
        """,
        tmp_path,
    )
    assert Path(folder).is_dir() and alive(int(child))
    process.send_signal(signal.SIGKILL)
    reap(process)
    assert wait_until(lambda: not Path(folder).exists()), "the folder was left"
    assert wait_until(lambda: not alive(int(child))), "the child was left running"


def test_the_watcher_handle_goes_at_exit_quietly_and_the_watcher_stays(tmp_path: Path) -> None:
    """What the exit does with the watcher's handle: let it go with no "subprocess is
    still running" ResourceWarning (the watcher is meant to outlive the process), while
    the watcher runs on and still ends with its last writer."""
    script = tmp_path / "child.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import gc, sys, warnings
            warnings.simplefilter("default")
            sys.path.insert(0, {str(Path(_lifetime.__file__).parents[1])!r})
            from atepomdp import _lifetime
            with _lifetime.temporary_folder("lifetime-test-", dir={str(tmp_path)!r}):
                pass
            print(_lifetime._registry.watcher.pid, flush=True)
            _lifetime._registry.let_watcher_outlive()
            gc.collect()
            print("READY", flush=True)
            sys.stdin.readline()
            """
        )
    )
    process = subprocess.Popen(
        [sys.executable, str(script)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None and process.stdin is not None
    watcher = int(process.stdout.readline())
    assert process.stdout.readline().strip() == "READY"
    assert alive(watcher), "letting go of the handle stopped the watcher"
    _, err = process.communicate("\n", timeout=30)
    assert "still running" not in err and "ResourceWarning" not in err, err
    assert wait_until(lambda: not alive(watcher)), "the watcher outlived its last writer"


def test_pool_workers_die_with_their_parent(tmp_path: Path) -> None:
    """A parent with two busy pool workers is killed with SIGKILL: the workers end."""
    process, pids = start_python(
        f"""
        import os, sys, time
        sys.path.insert(0, {str(Path(_lifetime.__file__).parents[1])!r})
        from atepomdp import _lifetime

        def busy(_):
            time.sleep(600)

        if __name__ == "__main__":
            with _lifetime.worker_pool(2) as pool:
                futures = [pool.submit(busy, k) for k in range(2)]
                time.sleep(1.0)
                for pid in pool._processes:
                    print(pid, flush=True)
                print("READY", flush=True)
                time.sleep(600)
        """,
        tmp_path,
    )
    workers = [int(p) for p in pids]
    assert workers and all(alive(p) for p in workers)
    process.send_signal(signal.SIGKILL)
    reap(process)
    assert wait_until(lambda: not any(alive(p) for p in workers)), "workers were orphaned"


def _sleep(seconds: float) -> float:
    """A pool task that takes its time."""
    time.sleep(seconds)
    return seconds


def test_an_exception_stops_the_workers_at_once() -> None:
    """Leaving the pool's block by an exception does not wait for the running tasks."""
    began = time.monotonic()
    with pytest.raises(RuntimeError), _lifetime.worker_pool(2) as pool:
        futures = [pool.submit(_sleep, 60) for _ in range(4)]
        workers = list(pool._processes)
        time.sleep(0.3)
        raise RuntimeError("stop")
    assert time.monotonic() - began < 40  # the tasks sleep 60 s: they were not waited for
    assert all(not alive(p) for p in workers)
    # the queued tasks are cancelled at once; the running ones are failed by the pool's
    # manager thread as soon as it sees their workers gone
    assert wait_until(lambda: all(f.cancelled() or f.done() for f in futures), within=10)


def test_jobs_are_capped_at_the_usable_cores() -> None:
    """More jobs than cores: the cores, and a warning; fewer: as asked, silently."""
    cores = len(os.sched_getaffinity(0))
    with pytest.warns(UserWarning, match=f"jobs 1000 is more than the {cores} usable cores"):
        assert _lifetime.worker_count(1000) == cores
    assert _lifetime.worker_count(1) == 1


def test_an_interrupted_command_ends_though_a_signal_left_a_pool_lock_held(
    tmp_path: Path,
) -> None:
    """An exception a signal raises can leave a lock held: here the pool's queue of work
    ids, as an interrupted `submit` would, while its manager thread then waits for that
    lock. The command-line tool's end after an interruption does not wait for it (Python's
    own exit would join that thread for ever): exit 143 and its one line."""
    script = tmp_path / "interrupted.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import sys, time
            sys.path.insert(0, {str(Path(_lifetime.__file__).parents[1])!r})
            from atepomdp._lifetime import worker_pool
            from atepomdp.cli import _interrupted
            from atepomdp.errors import Terminated

            if __name__ == "__main__":
                with worker_pool(2) as pool:
                    pool.submit(time.sleep, 0.3)
                    pool._work_ids.mutex.acquire()
                    time.sleep(1.0)  # the task ends: the manager thread waits for the lock
                    try:
                        raise Terminated(15)
                    except Terminated as exc:
                        _interrupted(exc)
            """
        )
    )
    try:
        done = subprocess.run(
            [sys.executable, str(script)], capture_output=True, text=True, timeout=60
        )
    except subprocess.TimeoutExpired:
        pytest.fail("the interrupted program hung at its exit")
    assert done.returncode == 143, done.stderr
    assert done.stderr.strip().splitlines()[-1] == "Terminated."
