"""Where a study's results live: one Parquet file per finished task, then one per study.

``DIR/KIND/manifest.json`` holds the study's parameters (a folder of other parameters is
refused, so results never mix); ``DIR/KIND/parts/KEY.parquet`` is one finished task,
written atomically as it finishes (a killed run leaves only whole files, and a restart
runs only the tasks without one); ``DIR/KIND.parquet`` is every task's rows in the
study's task order, written when the study is complete (the same bytes whatever the
workers and the order they finished in). Needs pyarrow (the `studies` extra).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from atepomdp import _io
from atepomdp.errors import ExperimentError
from atepomdp.experiment.studies.kinds import StudyKind, Task

MANIFEST_FORMAT = "atepomdp-study-1"
EXTRA = "pip install 'atepomdp[studies]'"


def pyarrow() -> Any:
    """The pyarrow module, or an ExperimentError saying how to install it."""
    try:
        import pyarrow as pa
        import pyarrow.parquet  # loads pa.parquet
    except ImportError as exc:
        raise ExperimentError(
            f"the studies write Parquet, which needs pyarrow ({exc}); install the "
            f"optional extra: {EXTRA}"
        ) from None
    return pa


_ARROW_TYPES = {"int64": "int64", "float64": "float64", "string": "string", "bool": "bool_"}


def arrow_schema(kind: StudyKind | type[StudyKind]) -> Any:
    """The Parquet schema of a kind's results (`StudyKind.columns`)."""
    pa = pyarrow()
    return pa.schema([(name, getattr(pa, _ARROW_TYPES[t])()) for name, t in kind.columns])


class StudyStore:
    """The results of one study under DIR: its manifest, its tasks' files, the whole."""

    def __init__(self, root: str | Path, kind: StudyKind) -> None:
        self.root = Path(root)
        self.kind = kind
        self.folder = self.root / kind.name
        self.parts = self.folder / "parts"
        self.schema = arrow_schema(kind)

    @property
    def manifest_path(self) -> Path:
        """DIR/KIND/manifest.json."""
        return self.folder / "manifest.json"

    @property
    def result_path(self) -> Path:
        """DIR/KIND.parquet: the whole study, once complete."""
        return self.root / f"{self.kind.name}.parquet"

    def open(self) -> None:
        """Create the folders and the manifest, or check an existing manifest matches."""
        wanted = {
            "format": MANIFEST_FORMAT,
            "kind": self.kind.name,
            "parameters": self.kind.parameters(),
        }
        if self.manifest_path.is_file():
            try:
                found = json.loads(self.manifest_path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise ExperimentError(
                    f"{self.manifest_path}: unreadable manifest ({exc})"
                ) from None
            if found != json.loads(json.dumps(wanted)):
                theirs = found.get("parameters") if isinstance(found, dict) else found
                raise ExperimentError(
                    f"{self.folder} holds a {self.kind.name} study of other parameters "
                    f"({_describe(theirs)}; asked: {_describe(wanted['parameters'])}): "
                    "use another output folder, or the same options to resume it"
                )
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ExperimentError(f"cannot create {self.parts}: {exc.strerror or exc}") from None
        if not self.manifest_path.is_file():
            _io.write_text(self.manifest_path, json.dumps(wanted, indent=1, sort_keys=True) + "\n")

    def part_path(self, task: Task) -> Path:
        """The file of one finished task."""
        return self.parts / f"{task.key}.parquet"

    def done(self) -> set[str]:
        """The keys of the tasks whose results are stored."""
        if not self.parts.is_dir():
            return set()
        return {p.name[: -len(".parquet")] for p in self.parts.glob("*.parquet")}

    def table(self, frame: pd.DataFrame) -> Any:
        """A frame of the kind's columns as an Arrow table of its schema."""
        pa = pyarrow()
        try:
            table = pa.Table.from_pandas(
                frame.loc[:, self.kind.column_names()], schema=self.schema, preserve_index=False
            )
        except (KeyError, pa.ArrowInvalid, pa.ArrowTypeError) as exc:
            raise ExperimentError(f"{self.kind.name}: rows do not fit its schema ({exc})") from None
        return table.replace_schema_metadata(None)  # no library versions in the files

    def write(self, task: Task, frame: pd.DataFrame) -> Path:
        """Store one finished task's rows (atomically)."""
        return _io.write_parquet(self.part_path(task), self.table(frame))

    def read(self, tasks: Iterable[Task]) -> pd.DataFrame:
        """The stored rows of these tasks (those done), in the given order."""
        pq = pyarrow().parquet
        done = self.done()
        tables = [pq.read_table(self.part_path(t)) for t in tasks if t.key in done]
        if not tables:
            return self.schema.empty_table().to_pandas()
        return pyarrow().concat_tables(tables).to_pandas()

    def consolidate(self, tasks: Sequence[Task]) -> Path:
        """Write DIR/KIND.parquet: every task's rows in task order (all must be done)."""
        missing = [t.key for t in tasks if t.key not in self.done()]
        if missing:
            raise ExperimentError(
                f"{self.kind.name}: {len(missing)} task(s) not done yet (first: {missing[0]})"
            )
        pq = pyarrow().parquet
        tables = [pq.read_table(self.part_path(t)) for t in tasks]
        whole = pyarrow().concat_tables(tables) if tables else self.schema.empty_table()
        return _io.write_parquet(self.result_path, whole)


def _describe(parameters: Any) -> str:
    """Parameters as `a=1, b=2` for an error message."""
    if not isinstance(parameters, dict):
        return str(parameters)
    return ", ".join(f"{k}={v}" for k, v in sorted(parameters.items()))


def read_results(path: str | Path) -> pd.DataFrame:
    """A study's Parquet file (DIR/KIND.parquet) as a frame."""
    path = Path(path)
    if not path.is_file():
        raise ExperimentError(f"{path}: no such results file")
    return pyarrow().parquet.read_table(path).to_pandas()
