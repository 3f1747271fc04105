"""What a study at scale is: a *kind* of study that splits into independent, seeded tasks.

A `StudyKind` names itself, declares the columns of its results (the Parquet schema, by
`COLUMN_TYPES`), says what its results depend on (`parameters`, the store's manifest),
lists its tasks and runs one task into a frame of those columns. A task is a pure
function of its parameters (every seed is in them), so the results are the same in any
order, on any number of workers, and a resumed study gives what an uninterrupted one
would. A kind that measures time (``timed``) runs one task at a time in the client, so no
two measurements share the machine; it may also decline a task from what the earlier
ones found (`skip`). New studies plug in as further kinds (`register`).
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

import pandas as pd

from atepomdp.errors import ExperimentError

#: the column types a study's results may have (their Parquet types)
COLUMN_TYPES: tuple[str, ...] = ("int64", "float64", "string", "bool")
_KEY_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


@dataclass(frozen=True)
class Task:
    """One unit of a study: a key unique in the study (a file name) and what to run."""

    key: str
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """A key is a plain file name, so a task's results file cannot land elsewhere."""
        if not _KEY_RE.match(self.key):
            raise ExperimentError(f"task key {self.key!r}: letters, digits, '.', '_', '-' only")


class StudyKind(ABC):
    """A kind of study: its name, result columns, parameters, tasks and how one runs."""

    name: ClassVar[str]
    #: (column, type from `COLUMN_TYPES`) of every result row, in order
    columns: ClassVar[tuple[tuple[str, str], ...]]
    #: measures time: its tasks run one at a time in the client process
    timed: ClassVar[bool] = False

    @abstractmethod
    def parameters(self) -> dict[str, Any]:
        """What the results depend on (JSON-able): a store of other parameters is refused.
        Leave out what only adds tasks (a count), so a grown study reuses what was done."""

    @abstractmethod
    def tasks(self) -> list[Task]:
        """Every task of the study, in the order its results are gathered."""

    @abstractmethod
    def run(self, task: Task) -> pd.DataFrame:
        """One task's result rows, with exactly `columns`."""

    def skip(self, task: Task, finished: pd.DataFrame) -> str | None:
        """Why not to run ``task`` given the rows of the tasks finished before it (a timed
        kind's earlier measurements), or None to run it."""
        return None

    def skipped(self, task: Task, reason: str) -> pd.DataFrame:
        """The rows that stand for a task `skip` declined (stored like any result)."""
        raise ExperimentError(f"{self.name} does not skip tasks ({task.key}: {reason})")

    @classmethod
    def column_names(cls) -> list[str]:
        """The result columns' names, in order."""
        return [name for name, _ in cls.columns]


def run_task(kind: StudyKind, task: Task) -> pd.DataFrame:
    """A worker's entry point: run one task and check its columns."""
    frame = kind.run(task)
    expected = kind.column_names()
    if list(frame.columns) != expected:
        missing = [c for c in expected if c not in frame.columns]
        extra = [c for c in frame.columns if c not in expected]
        raise ExperimentError(
            f"{kind.name} task {task.key}: result columns differ from the study's "
            f"(missing: {', '.join(missing) or '-'}; extra: {', '.join(extra) or '-'})"
        )
    return frame


_KINDS: dict[str, type[StudyKind]] = {}
K = TypeVar("K", bound=type[StudyKind])


def register(kind: K) -> K:
    """Add a kind of study to the registry (a class decorator; its name must be new)."""
    if kind.name in _KINDS:
        raise ExperimentError(f"study kind {kind.name!r} is registered already")
    for column, kind_type in kind.columns:
        if kind_type not in COLUMN_TYPES:
            raise ExperimentError(f"{kind.name}: column {column!r} has unknown type {kind_type!r}")
    _KINDS[kind.name] = kind
    return kind


def kinds() -> dict[str, type[StudyKind]]:
    """The registered kinds of study, by name, in registration order."""
    return dict(_KINDS)


def kind_named(name: str) -> type[StudyKind]:
    """The kind of study called ``name``; ExperimentError naming the kinds if none."""
    try:
        return _KINDS[name]
    except KeyError:
        known = ", ".join(_KINDS) or "none"
        raise ExperimentError(f"unknown study kind {name!r} (kinds: {known})") from None
