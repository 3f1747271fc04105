"""One pomdp-solve process: run in a scratch folder, its progress read, its deadline kept.

`scratch_folder(inputs)` is a fresh temporary folder holding the run's input files (short
fixed names, so long or odd paths never reach the C program), removed afterwards.
`SolverProcess` runs the binary there: stdout is read line by line, each finished epoch
(`EpochStat`) goes to the progress callback (an exception it raises kills the run at once
and is re-raised, so a caller can stop a run it has seen enough of), stderr goes to a file,
and a run with a time limit that has not ended well after it gets SIGINT (pomdp-solve then
finishes its epoch and writes its files), then SIGKILL.
"""

from __future__ import annotations

import contextlib
import re
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from atepomdp._lifetime import forget_child, temporary_folder, track_child
from atepomdp.errors import SolverError

# a run with -time_limit that has not ended this long after the limit gets SIGINT (which
# makes pomdp-solve finish its epoch and write the files), then is killed
GRACE_FACTOR = 1.0
GRACE_SECONDS = 30.0

_EPOCH = re.compile(r"Epoch:\s*(\d+)\.\.\.")
_VECTORS = re.compile(
    r"(\d+) vectors in\s+([0-9.]+) secs\.(?:\s*\(([0-9.]+) total\))?(?:\s*\(err=([^)]*)\))?"
)


@dataclass(frozen=True)
class EpochStat:
    """One `Epoch: N...V vectors in T secs.` line of the solver's progress."""

    epoch: int
    vectors: int
    seconds: float
    error: float | None = None  # the `(err=…)` the original prints; inf while unbounded


def parse_epochs(lines: Sequence[str]) -> list[EpochStat]:
    """Per-epoch stats from pomdp-solve's stdout (the grid method splits an epoch's line)."""
    parser = EpochParser()
    for line in lines:
        parser.feed(line)
    return parser.stats


class EpochParser:
    """Incremental reader of `Epoch: N...` / `V vectors in T secs.` pairs."""

    def __init__(self) -> None:
        self.stats: list[EpochStat] = []
        self._epoch: int | None = None

    def feed(self, line: str) -> EpochStat | None:
        """Read one stdout line; returns the epoch it completes, if any."""
        found = None
        for match in _EPOCH.finditer(line):
            self._epoch = int(match.group(1))
        start = line.rfind("...")  # the count follows the epoch header on the same line
        vectors = _VECTORS.search(line, start + 3 if start >= 0 else 0)
        if vectors and self._epoch is not None:
            error = vectors.group(4)
            found = EpochStat(
                self._epoch,
                int(vectors.group(1)),
                float(vectors.group(2)),
                _parse_error(error) if error is not None else None,
            )
            self.stats.append(found)
            self._epoch = None
        return found


def _parse_error(text: str) -> float | None:
    """The `err=` field: a number, `inf`, or None when unreadable."""
    try:
        return float(text)
    except ValueError:
        return None


@contextlib.contextmanager
def scratch_folder(inputs: Mapping[str, str]) -> Iterator[Path]:
    """A temporary folder holding ``inputs`` (file name -> text), removed afterwards,
    however the program ends (`atepomdp._lifetime.temporary_folder`)."""
    with temporary_folder(prefix="atepomdp-solve-") as work:
        for name, content in inputs.items():
            (work / name).write_text(content)
        yield work


class SolverProcess:
    """One pomdp-solve process: stdout read line by line (for progress), stderr to a file,
    and the deadline of a time-limited run enforced with SIGINT, then SIGKILL."""

    def __init__(
        self,
        binary: Path,
        args: list[str],
        work: Path,
        progress: Callable[[EpochStat], None] | None,
        time_limit: float | None,
    ) -> None:
        self.lines: list[str] = []
        self.returncode: int | None = None
        self.interrupted = False
        self.killed = False
        self.deadline = time_limit * (1 + GRACE_FACTOR) + GRACE_SECONDS if time_limit else None
        self._progress = progress
        self._parser = EpochParser()
        self._stderr_path = work / ".stderr"
        self._callback_error: BaseException | None = None
        self._start = time.perf_counter()
        with open(self._stderr_path, "w") as err:
            try:
                self._proc = subprocess.Popen(
                    [str(binary), *args],
                    cwd=work,
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.PIPE,
                    stderr=err,
                    text=True,
                    errors="replace",
                    bufsize=1,
                )
            except OSError as exc:
                raise SolverError(f"could not run {binary}: {exc}") from None
        track_child(self._proc)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.wall_time = 0.0

    def _read(self) -> None:
        """Collect stdout lines and report each finished epoch; a callback that raises
        stops the run (SIGKILL: its output is not wanted) and its exception is kept."""
        assert self._proc.stdout is not None
        for line in self._proc.stdout:
            self.lines.append(line)
            stat = self._parser.feed(line)
            if stat is not None and self._progress is not None and not self._callback_error:
                try:
                    self._progress(stat)
                except BaseException as exc:  # re-raised in the caller's thread
                    self._callback_error = exc
                    self._proc.kill()

    def wait(self) -> None:
        """Wait for the process, enforcing the deadline; Ctrl-C stops the child too."""
        try:
            if self.deadline is None:
                self._proc.wait()
            else:
                # The reader ends when the child's output closes, as it exits: waiting for
                # it sleeps until then, where a wait with a timeout polls (up to 50 ms late)
                began = time.monotonic()
                self._reader.join(timeout=self.deadline)
                left = max(0.0, self.deadline - (time.monotonic() - began))
                try:
                    self._proc.wait(timeout=left)
                except subprocess.TimeoutExpired:
                    self.interrupted = True
                    self._proc.send_signal(signal.SIGINT)
                    try:
                        self._proc.wait(timeout=GRACE_SECONDS)
                    except subprocess.TimeoutExpired:
                        self.killed = True
                        self._proc.kill()
                        self._proc.wait()
        except BaseException:
            self._proc.kill()
            self._proc.wait()
            raise
        finally:
            forget_child(self._proc)
            self._reader.join()
            if self._proc.stdout is not None:
                self._proc.stdout.close()
            self.wall_time = time.perf_counter() - self._start
        self.returncode = self._proc.returncode
        if self._callback_error is not None:
            raise self._callback_error

    def stderr(self) -> str:
        """What the process wrote on stderr."""
        return self._stderr_path.read_text(errors="replace")
