"""Running a study's tasks: in this process, in worker processes, or on a Dask cluster.

`Engine` says where: ``serial``, ``processes`` (``--jobs N``: one machine, no Dask) or
``dask`` (a `LocalCluster` of W single-threaded worker processes on the loopback, or the
scheduler at ``tcp://HOST:PORT``, whose workers must have this package installed).
`run_study` runs every task not yet in the store and writes each one's rows as it
finishes (`StudyStore.write`), so an interrupted study resumes where it stopped; the
client writes, so workers need not share its file system. A timed kind runs serially
here whatever the engine (its measurements must not share the machine).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import pandas as pd

from atepomdp.errors import AtepomdpError, ExperimentError
from atepomdp.experiment.studies.kinds import StudyKind, Task, run_task
from atepomdp.experiment.studies.store import EXTRA, StudyStore

#: called in the client as each task is ready: (task, how) with how "ran", "resumed", "skipped"
OnDone = Callable[[Task, str], None]
ENGINES = ("serial", "processes", "dask")


@dataclass(frozen=True)
class Engine:
    """Where tasks run: ``serial``; ``processes`` with ``workers``; ``dask`` on a
    LocalCluster of ``workers`` or at ``address``."""

    kind: str = "serial"
    workers: int = 1
    address: str | None = None
    connect_seconds: float = 10.0  # how long to try to reach the scheduler at `address`

    def __post_init__(self) -> None:
        """Refuse an unknown engine or a worker count below one."""
        if self.kind not in ENGINES:
            raise ExperimentError(f"unknown engine {self.kind!r} (engines: {', '.join(ENGINES)})")
        if self.workers < 1:
            raise ExperimentError(f"workers must be at least 1, not {self.workers}")

    @classmethod
    def parse(cls, scheduler: str | None = None, jobs: int | None = None) -> Engine:
        """From the command line: ``--scheduler local[:W] | tcp://HOST:PORT`` or ``--jobs N``
        (processes; 1: serial). Neither: a LocalCluster of 2 workers."""
        if scheduler is not None and jobs is not None:
            raise ExperimentError("give --scheduler (Dask) or --jobs (processes), not both")
        if jobs is not None:
            return cls("serial") if jobs == 1 else cls("processes", jobs)
        text = (scheduler or "local").strip()
        if text.startswith("tcp://"):
            host, _, port = text[len("tcp://") :].rpartition(":")
            if not host or not port.isdigit() or not 0 < int(port) < 65536:
                raise ExperimentError(f"scheduler {text!r}: expected tcp://HOST:PORT")
            return cls("dask", 1, text)
        name, _, count = text.partition(":")
        if name != "local" or (count and not count.isdigit()):
            raise ExperimentError(
                f"scheduler {text!r}: expected local, local:WORKERS or tcp://HOST:PORT"
            )
        return cls("dask", int(count) if count else 2)

    def describe(self) -> str:
        """One line for the log: `a Dask LocalCluster of 2 workers`."""
        if self.kind == "serial":
            return "this process"
        if self.kind == "processes":
            return f"{self.workers} worker processes"
        if self.address:
            return f"the Dask scheduler at {self.address}"
        return f"a Dask LocalCluster of {self.workers} worker(s)"


@dataclass
class StudyRun:
    """What `run_study` did: tasks run, resumed from the store, skipped; seconds."""

    tasks: int = 0
    ran: int = 0
    resumed: int = 0
    skipped: int = 0
    seconds: float = 0.0
    how: dict[str, str] = field(default_factory=dict)  # task key -> ran / resumed / skipped


def run_study(
    kind: StudyKind,
    store: StudyStore,
    engine: Engine | None = None,
    on_done: OnDone | None = None,
    tasks: list[Task] | None = None,
) -> StudyRun:
    """Run the tasks of ``kind`` not yet in ``store``; write each as it finishes.

    Args:
        kind: the study.
        store: where its results go (opened here: the manifest must match).
        engine: where the tasks run (default serial).
        on_done: told of every task as it is ready (resumed ones first).
        tasks: the tasks to run (default: all of the kind's).

    Returns:
        The counts, and how each task came to be done. ``DIR/KIND.parquet`` is written
        when every task of the kind is done.
    """
    engine = engine or Engine()
    began = time.perf_counter()
    every = kind.tasks()
    chosen = every if tasks is None else tasks
    keys = [t.key for t in chosen]
    if len(set(keys)) != len(keys):
        raise ExperimentError(f"{kind.name}: task keys repeat")
    store.open()
    done = store.done()
    report = StudyRun(tasks=len(chosen))

    def finished(task: Task, how: str) -> None:
        """Count a ready task and tell the caller."""
        report.how[task.key] = how
        setattr(report, how, getattr(report, how) + 1)
        if on_done is not None:
            on_done(task, how)

    for task in chosen:
        if task.key in done:
            finished(task, "resumed")
    todo = [t for t in chosen if t.key not in done]
    if kind.timed or engine.kind == "serial" or not todo:
        _run_serial(kind, store, chosen, todo, finished)
    elif engine.kind == "processes":
        _run_processes(kind, store, todo, engine.workers, finished)
    else:
        _run_dask(kind, store, todo, engine, finished)
    complete = not [t for t in every if t.key not in store.done()]
    if complete and (report.ran or report.skipped or not store.result_path.is_file()):
        store.consolidate(every)
    report.seconds = time.perf_counter() - began
    return report


def _run_serial(
    kind: StudyKind,
    store: StudyStore,
    chosen: list[Task],
    todo: list[Task],
    finished: Callable[[Task, str], None],
) -> None:
    """One task after another in this process; a kind that skips sees the earlier rows."""
    skips = type(kind).skip is not StudyKind.skip
    waiting = {t.key for t in todo}
    frames = [store.read(t for t in chosen if t.key not in waiting)] if skips else []
    for task in todo:
        reason = kind.skip(task, _concat(frames, kind)) if skips else None
        if reason is not None:
            frame, how = kind.skipped(task, reason), "skipped"
        else:
            frame, how = _labelled(kind, task, partial(run_task, kind, task)), "ran"
        store.write(task, frame)
        if skips:
            frames.append(frame)
        finished(task, how)


def _concat(frames: list[pd.DataFrame], kind: StudyKind) -> pd.DataFrame:
    """The rows so far (an empty frame of the kind's columns when none)."""
    parts = [f for f in frames if not f.empty]
    if not parts:
        return pd.DataFrame(columns=kind.column_names())
    return pd.concat(parts, ignore_index=True)


def _labelled(kind: StudyKind, task: Task, call: Callable[[], pd.DataFrame]) -> pd.DataFrame:
    """A task's rows; a user-facing failure's message names the task."""
    try:
        return call()
    except AtepomdpError as exc:
        raise ExperimentError(f"{kind.name} task {task.key}: {exc}") from exc


def _run_processes(
    kind: StudyKind,
    store: StudyStore,
    todo: list[Task],
    workers: int,
    finished: Callable[[Task, str], None],
) -> None:
    """Tasks in worker processes; each written as it finishes; an interruption cancels the
    rest."""
    pool = ProcessPoolExecutor(max_workers=workers)
    pending: dict[Future[pd.DataFrame], Task] = {}
    try:
        for task in todo:
            pending[pool.submit(run_task, kind, task)] = task
        while pending:
            ready, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in ready:
                task = pending.pop(future)
                store.write(task, _labelled(kind, task, future.result))
                finished(task, "ran")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _distributed() -> Any:
    """The dask.distributed module, or an ExperimentError saying how to install it."""
    try:
        import distributed
    except ImportError as exc:
        raise ExperimentError(
            f"a study on Dask needs dask.distributed ({exc}); install the optional extra: "
            f"{EXTRA}, or run on one machine with --jobs N"
        ) from None
    return distributed


@contextmanager
def _client(engine: Engine) -> Iterator[Any]:
    """A Dask client of the engine's cluster, closed (with its LocalCluster) afterwards."""
    distributed = _distributed()
    cluster = None
    try:
        if engine.address is None:
            cluster = distributed.LocalCluster(
                n_workers=engine.workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                # its HTTP server (health, metrics) on a free loopback port, no dashboard
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                silence_logs=logging.ERROR,
            )
            client = distributed.Client(cluster)
        else:
            try:
                client = distributed.Client(engine.address, timeout=f"{engine.connect_seconds}s")
            except OSError as exc:
                raise ExperimentError(
                    f"cannot reach the Dask scheduler at {engine.address}: {exc}"
                ) from None
        try:
            yield client
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


def _run_dask(
    kind: StudyKind,
    store: StudyStore,
    todo: list[Task],
    engine: Engine,
    finished: Callable[[Task, str], None],
) -> None:
    """Tasks on a Dask cluster, written here as they complete; an interruption cancels the
    rest."""
    distributed = _distributed()
    with _client(engine) as client:
        futures: dict[Any, Task] = {}
        try:
            for task in todo:
                key = f"{kind.name}-{task.key}"
                futures[client.submit(run_task, kind, task, key=key, pure=False)] = task
            for future in distributed.as_completed(list(futures)):
                task = futures.pop(future)
                store.write(task, _labelled(kind, task, future.result))
                finished(task, "ran")
        finally:
            if futures:
                client.cancel(list(futures), force=True)
