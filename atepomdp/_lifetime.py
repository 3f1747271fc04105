"""What the program leaves behind when it ends, however it ends: no child process still
running, no temporary folder or file.

Each process keeps a registry of what it must clean up: temporary folders
(`temporary_folder`), half-written files (`temporary_file`, used by the atomic writer)
and child processes (`track_child`). Three ways of ending are covered:

- An exception (Ctrl-C's KeyboardInterrupt, or `Terminated`, which `end_on_signals`
  makes SIGTERM and SIGHUP raise in the main process) unwinds through the ``with``
  blocks, which remove their folders and kill their children. The main process's
  handlers first send SIGTERM to its multiprocessing workers, so no pool waits for
  tasks nobody will read.
- A forked worker (`die_with_parent`, run in every pool worker) gets SIGTERM from the
  kernel when its parent ends (Linux ``PR_SET_PDEATHSIG``); its handler kills its
  children, removes its folders and files and exits at once, because a pool worker
  that unwound would only wait for the next task.
- Once the exception has unwound, the command-line tool ends at once (`end_now`), not
  through Python's exit: an exception a signal raises can leave a lock held (inside a
  pool's queue, say), and Python's exit joins each pool's manager thread, which may wait
  on that lock for ever.
- SIGKILL runs no code in the process. Every temporary folder and child is therefore
  also announced to a watcher process (started with the first folder, in a session of
  its own so Ctrl-C does not reach it) through a pipe that every process of the program
  holds; when the last of them has ended the pipe closes, and the watcher kills the
  children and removes the folders still announced.

`worker_pool(jobs)` is a process pool built on these rules; `worker_count(jobs)` caps a
number of processes at the usable cores.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import multiprocessing
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import warnings
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from types import FrameType
from typing import NoReturn

from atepomdp.errors import Terminated

_PR_SET_PDEATHSIG = 1  # linux/prctl.h
_ENDING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)

# the watcher: reads `+d HEX`, `-d HEX` (a folder, its path's bytes in hex), `+p PID`,
# `-p PID` lines; at end of input it kills the children and removes the folders left
_WATCHER = r"""
import os, shutil, signal, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)
folders, pids = set(), set()
for line in sys.stdin.buffer:
    parts = line.split()
    if len(parts) != 2 or len(parts[0]) != 2:
        continue
    target = folders if parts[0][1:] == b"d" else pids
    if parts[0][:1] == b"+":
        target.add(parts[1])
    else:
        target.discard(parts[1])
for pid in pids:
    try:
        os.kill(int(pid), signal.SIGKILL)
    except (OSError, ValueError):
        pass
for folder in folders:
    shutil.rmtree(os.fsdecode(bytes.fromhex(folder.decode())), ignore_errors=True)
"""


class _Registry:
    """This process's folders, files and children to clean up, and its watcher pipe."""

    def __init__(self) -> None:
        self.folders: set[str] = set()
        self.files: set[str] = set()
        self.children: dict[int, subprocess.Popen[str] | subprocess.Popen[bytes]] = {}
        self.lock = threading.Lock()
        self.watcher_fd: int | None = None
        self.watcher: subprocess.Popen[bytes] | None = None  # kept until exit
        self.watcher_failed = False

    def let_watcher_outlive(self) -> None:
        """Let go of the watcher's process handle without Popen's "still running"
        warning: the watcher is meant to outlive this process (it cleans up after it), and
        a handle collected while the interpreter shuts down would warn about it."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            self.watcher = None  # the last reference: Popen's finaliser runs here

    def announce(self, line: str) -> None:
        """Tell the watcher one line (started on first use; best effort)."""
        with self.lock:
            if self.watcher_fd is None and not self.watcher_failed:
                self.watcher, self.watcher_fd = _start_watcher()
                self.watcher_failed = self.watcher_fd is None
            if self.watcher_fd is None:
                return
            with contextlib.suppress(OSError):  # one write of < PIPE_BUF bytes: atomic
                os.write(self.watcher_fd, line.encode("ascii") + b"\n")


_registry = _Registry()
atexit.register(_registry.let_watcher_outlive)


def _start_watcher() -> tuple[subprocess.Popen[bytes] | None, int | None]:
    """Start the watcher process; it and the write end of its pipe (None, None if it
    cannot run)."""
    try:
        read_fd, write_fd = os.pipe()
        try:
            watcher = subprocess.Popen(
                [sys.executable, "-I", "-S", "-c", _WATCHER],
                stdin=read_fd,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
                close_fds=True,
            )
        finally:
            os.close(read_fd)
    except OSError:
        return None, None
    return watcher, write_fd


def _hex(path: str | os.PathLike[str]) -> str:
    """A path as the watcher reads it (its bytes in hex: any character survives)."""
    return os.fsencode(os.fspath(path)).hex()


def _after_fork_in_child() -> None:
    """A forked child owns nothing of its parent's; it shares the parent's watcher."""
    _registry.folders = set()
    _registry.files = set()
    _registry.children = {}
    _registry.lock = threading.Lock()


os.register_at_fork(after_in_child=_after_fork_in_child)


@contextlib.contextmanager
def temporary_folder(prefix: str, dir: str | os.PathLike[str] | None = None) -> Iterator[Path]:
    """A fresh private folder (`mkdtemp`), removed on leaving, on a signal, or after a
    SIGKILL by the watcher."""
    folder = tempfile.mkdtemp(prefix=prefix, dir=dir)
    _registry.folders.add(folder)
    _registry.announce(f"+d {_hex(folder)}")
    try:
        yield Path(folder)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        _registry.folders.discard(folder)
        _registry.announce(f"-d {_hex(folder)}")


@contextlib.contextmanager
def temporary_file(path: str | os.PathLike[str]) -> Iterator[None]:
    """Register a file being written (removed if a signal ends the process meanwhile)."""
    name = os.fspath(path)
    _registry.files.add(name)
    try:
        yield
    finally:
        _registry.files.discard(name)


def track_child(process: subprocess.Popen[str] | subprocess.Popen[bytes]) -> None:
    """Register a running child process: killed if a signal ends this process, or by the
    watcher after a SIGKILL of the program. `forget_child` once it has been waited for."""
    _registry.children[process.pid] = process
    _registry.announce(f"+p {process.pid}")


def forget_child(process: subprocess.Popen[str] | subprocess.Popen[bytes]) -> None:
    """A tracked child that has ended (and been waited for)."""
    _registry.children.pop(process.pid, None)
    _registry.announce(f"-p {process.pid}")


def _clean_up() -> None:
    """Kill this process's children, remove its folders and half-written files."""
    for process in list(_registry.children.values()):
        with contextlib.suppress(OSError):
            process.kill()
    for folder in list(_registry.folders):
        shutil.rmtree(folder, ignore_errors=True)
    for name in list(_registry.files):
        with contextlib.suppress(OSError):
            os.unlink(name)


def _end_worker(signum: int, frame: FrameType | None) -> None:
    """A worker's end on SIGTERM/SIGHUP: clean up and exit at once (`128 + signal`)."""
    _clean_up()
    os._exit(128 + signum)


def _stop_children() -> None:
    """SIGTERM to every multiprocessing child of this process (pool workers): a pool's
    shutdown then need not wait for tasks whose results nobody will read."""
    for worker in multiprocessing.active_children():
        with contextlib.suppress(OSError):
            worker.terminate()


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    """The main process's end on SIGTERM/SIGHUP: stop its workers, then unwind."""
    _stop_children()
    raise Terminated(signum)


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    """The main process's Ctrl-C: stop its workers, then unwind as Python does."""
    _stop_children()
    raise KeyboardInterrupt


def end_now(code: int) -> NoReturn:
    """End this process with exit status ``code`` at once, after an interruption has
    unwound: the workers, children, folders and half-written files still registered go,
    the output is flushed, and nothing a signal's exception may have left half done (a
    lock held) is waited for, as Python's own exit would."""
    _stop_children()
    _clean_up()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def end_on_signals() -> None:
    """In the main process: SIGTERM and SIGHUP raise `Terminated` (unwinding every
    cleanup, like Ctrl-C), each of them and Ctrl-C first stop the pool workers, and every
    forked child dies with this process."""
    global _forks_die_with_parent
    if threading.current_thread() is not threading.main_thread():
        return
    for number in _ENDING_SIGNALS:
        if signal.getsignal(number) is not signal.SIG_IGN:
            signal.signal(number, _raise_terminated)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _raise_interrupt)
    if not _forks_die_with_parent:
        os.register_at_fork(before=_remember_parent, after_in_child=_die_with_remembered_parent)
        _forks_die_with_parent = True


_parent_pid = 0
_forks_die_with_parent = False


def _remember_parent() -> None:
    """Before a fork: the process the child must die with."""
    global _parent_pid
    _parent_pid = os.getpid()


def _die_with_remembered_parent() -> None:
    """After a fork, in the child: `die_with_parent` of the process that forked it."""
    die_with_parent(_parent_pid)


def die_with_parent(parent: int | None = None) -> None:
    """In a forked worker: SIGTERM from the kernel when ``parent`` (the process that
    forked it) ends (Linux), and SIGTERM/SIGHUP clean up and exit at once."""
    for number in _ENDING_SIGNALS:
        signal.signal(number, _end_worker)
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    if parent and os.getppid() != parent:  # the parent ended before the request
        _end_worker(int(signal.SIGTERM), None)


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def worker_count(jobs: int, what: str = "jobs") -> int:
    """``jobs`` capped at the usable cores, with a warning when it was more: more
    processes than cores only add memory and switching."""
    cores = usable_cores()
    if jobs > cores:
        warnings.warn(
            f"{what} {jobs} is more than the {cores} usable cores; using {cores}",
            stacklevel=2,
        )
        return cores
    return max(1, int(jobs))


@contextlib.contextmanager
def worker_pool(jobs: int) -> Iterator[ProcessPoolExecutor]:
    """A process pool of ``worker_count(jobs)`` workers that die with this process; when
    the block is left by an exception the workers are stopped at once, not waited for."""
    pool = ProcessPoolExecutor(
        max_workers=worker_count(jobs), initializer=die_with_parent, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        stop_workers(pool)
        raise
    else:
        pool.shutdown(wait=True)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now (SIGTERM, then SIGKILL) and drop its queued tasks."""
    # the executor has no public way to reach its processes before Python 3.14
    workers = list(getattr(pool, "_processes", {}).values())
    for worker in workers:
        with contextlib.suppress(OSError):
            worker.terminate()
    for worker in workers:
        worker.join(timeout=5)
        if worker.is_alive():
            with contextlib.suppress(OSError):
                worker.kill()
            worker.join(timeout=5)
    pool.shutdown(wait=False, cancel_futures=True)
