"""The results folder a reproduction owns: its manifest, its lock, and what it holds.

`claim(out, force)` is held for the whole run. It refuses a folder that holds files but
no manifest of ours (a user's own folder, whose `report.md` or `episodes.csv` a run would
replace) unless ``force``; refuses a folder with a symbolic link to a folder anywhere in it
(a write would land outside; links to files are replaced by the atomic writer, never
written through); and takes an exclusive lock (`LOCK_NAME`, released however the process
ends), so a second run into the same folder stops at once with a message instead of
racing the first. A folder it takes gets a manifest at once (marked unfinished), so a run
killed before its end resumes without --force; the temporaries of a run killed mid-write
(a SIGKILL runs no clean-up) are removed when the next run takes the folder.
`Claim.finish(produced, facts)` removes the files the previous run's manifest listed that
this run did not produce (stale tables and figures never sit beside a report that does
not describe them) and writes the manifest (`MANIFEST_NAME`): the run's facts and every
file it produced.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from atepomdp import _io
from atepomdp.errors import ExperimentError

MANIFEST_NAME = "reproduction.json"
LOCK_NAME = ".reproduce.lock"
KIND = "atepomdp-reproduce-1"  # the manifest's mark; bump when its layout changes


@dataclass
class Claim:
    """A results folder held by this run: the files its previous run listed."""

    out: Path
    previous: list[str] = field(default_factory=list)  # relative paths, from the manifest

    def finish(self, produced: Iterable[Path], facts: dict[str, Any]) -> list[str]:
        """Remove what the previous run listed and this one did not produce, write the
        manifest (of the produced files inside the folder); the relative paths removed."""
        inside = {r for r in map(self.relative, produced) if _plain_relative(r)}
        mine = sorted(inside - {MANIFEST_NAME, LOCK_NAME})
        kept = set(mine)
        removed = []
        for name in self.previous:
            if name in kept or not _plain_relative(name):
                continue
            path = self.out / name
            if path.is_symlink() or path.is_file():
                path.unlink()
                removed.append(name)
                _remove_empty_folders(path.parent, self.out)
        record = {"kind": KIND, "state": "finished", **facts, "files": mine, "removed": removed}
        _io.write_text(self.out / MANIFEST_NAME, json.dumps(record, indent=1) + "\n")
        return removed

    def relative(self, path: Path) -> str:
        """A produced file's path relative to the folder (as the manifest lists it)."""
        return Path(os.path.relpath(Path(path), self.out)).as_posix()


@contextlib.contextmanager
def claim(out: Path, force: bool = False) -> Iterator[Claim]:
    """Hold ``out`` for one run (see the module's description); ExperimentError if it
    cannot be: not a folder, another run's, a user's own (without ``force``), or a
    symbolic link to a folder inside it."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ExperimentError(f"{out} is not a folder")
    previous = _manifest_files(out)
    if previous is None and not force and _holds_files(out):
        raise ExperimentError(
            f"{out} holds files but was not made by `atepomdp reproduce` (it has no "
            f"{MANIFEST_NAME}): refusing to write into it, where files of the same names "
            "would be replaced; choose a new or empty folder, or give --force"
        )
    _refuse_folder_links(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
    except OSError as exc:
        raise ExperimentError(f"cannot use {out} as the results folder: {exc.strerror}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise ExperimentError(f"cannot lock {out / LOCK_NAME}: {exc.strerror}") from None
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
            raise ExperimentError(
                f"another `atepomdp reproduce`{f' (process {holder})' if holder else ''} "
                f"is writing into {out}; wait for it to finish or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        if previous is not None:  # a run killed mid-write left its temporaries here
            for leftover in _io.leftover_temporaries(out):
                leftover.unlink(missing_ok=True)
        if previous is None:  # ours from now on, even if this run is killed before its end
            record = {"kind": KIND, "state": "unfinished", "files": [], "removed": []}
            _io.write_text(out / MANIFEST_NAME, json.dumps(record, indent=1) + "\n")
        yield Claim(out, previous or [])
    finally:
        os.close(fd)  # releases the lock (as the end of the process would)


def _manifest_files(out: Path) -> list[str] | None:
    """The files the folder's manifest lists; None when there is no manifest of ours."""
    try:
        record = json.loads((out / MANIFEST_NAME).read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("kind") != KIND:
        return None
    files = record.get("files")
    if not isinstance(files, list):
        return []
    return [name for name in files if isinstance(name, str)]


def _holds_files(out: Path) -> bool:
    """Whether the folder exists and holds anything besides a lock of ours."""
    if not out.is_dir():
        return False
    return any(entry.name != LOCK_NAME for entry in out.iterdir())


def _refuse_folder_links(out: Path) -> None:
    """ExperimentError naming the first symbolic link to a folder inside ``out``."""
    if not out.is_dir():
        return
    for folder, subfolders, _ in os.walk(out):
        for name in subfolders:
            path = Path(folder) / name
            if path.is_symlink():
                raise ExperimentError(
                    f"{path} is a symbolic link to a folder: refusing to write through it "
                    "(the results would land outside the results folder); remove the link"
                )


def _plain_relative(name: str) -> bool:
    """A manifest entry that stays inside the folder (no absolute path, no `..`)."""
    parts = Path(name).parts
    return bool(parts) and not Path(name).is_absolute() and ".." not in parts


def _remove_empty_folders(folder: Path, top: Path) -> None:
    """Remove ``folder`` and its parents up to (not including) ``top`` while empty."""
    while folder != top and top in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent
