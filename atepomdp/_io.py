"""The one way the package writes a file: whole or not at all, readable like any file.

Each writer makes a temporary file beside the target (`mkstemp`, so two writers never
share a name), gives it the mode a plain ``open()`` would (0666 less the umask, not
mkstemp's private 0600), writes and fsyncs it, renames it over the target and fsyncs the
folder. A reader sees the old file or the whole new one; a crash leaves no half-written
output; a temporary left by a signal is removed (`atepomdp._lifetime`), and only a
SIGKILL in the middle of a write can leave a hidden ``.NAME.*`` one. A target that is a
symbolic link is replaced, never written through; a failure is an `OutputError` naming
the target. `recording()` lists what a block wrote.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from atepomdp._lifetime import temporary_file
from atepomdp.errors import OutputError

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa
    from matplotlib.figure import Figure


_recorders: list[list[Path]] = []


@contextlib.contextmanager
def recording() -> Iterator[list[Path]]:
    """Collect the path of every file this process writes inside the block, as given:
    what a run produced (a results folder's manifest lists them)."""
    written: list[Path] = []
    _recorders.append(written)
    try:
        yield written
    finally:
        _recorders.remove(written)


def record_written(paths: list[Path]) -> None:
    """Count files another process wrote for this one (its workers) as written here, in
    every open `recording()` block."""
    for written in _recorders:
        written.extend(paths)


def write_text(path: str | os.PathLike[str], text: str, *, durable: bool = True) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; the path written (``durable``: as
    for `write_bytes`)."""
    if not isinstance(text, str):
        raise TypeError(f"write_text needs a str, not {type(text).__name__}")
    return write_bytes(path, text.encode("utf-8"), durable=durable)


def write_bytes(path: str | os.PathLike[str], data: bytes, *, durable: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically; the path written.

    ``durable=False`` skips the two disk syncs (file and folder) that make the write
    survive a power cut: for files whose content is checked whenever they are read back
    (the solver cache's checksummed entries, a results folder's model files), where a
    sync costs more than the file and a lost one is found and made again.
    """
    return _write(path, lambda handle: handle.write(data), durable=durable)


def write_csv(
    path: str | os.PathLike[str], frame: pd.DataFrame, float_format: str | None = None
) -> Path:
    """Write a frame as CSV (no index, ``\\n`` line ends) atomically; the path written."""
    return write_text(path, csv_text(frame, float_format))


def csv_text(frame: pd.DataFrame, float_format: str | None = None) -> str:
    """A frame as the CSV text `write_csv` writes."""
    return str(frame.to_csv(index=False, lineterminator="\n", float_format=float_format))


def write_png(path: str | os.PathLike[str], figure: Figure, **savefig: Any) -> Path:
    """Write a matplotlib figure as PNG atomically (``savefig`` options passed on)."""
    return _write(path, lambda handle: figure.savefig(handle, format="png", **savefig))


def write_parquet(path: str | os.PathLike[str], table: pa.Table) -> Path:
    """Write an Arrow table as Parquet atomically (pyarrow, the `studies` extra)."""
    import pyarrow.parquet as pq

    return _write(path, lambda handle: pq.write_table(table, handle))


def append_line(path: str | os.PathLike[str], line: str) -> Path:
    """Add ``line`` and a line end to the text file ``path`` (made if missing) atomically:
    the file is rewritten whole through a temporary, so a reader or a crash sees every
    earlier line and the new one whole, or the file as it was. An existing file must end
    with a line end (an `OutputError` otherwise: it is not a file of whole lines)."""
    if "\n" in line:
        raise ValueError("append_line adds one line: the text holds a line end")
    target = Path(path)
    try:
        before = target.read_bytes() if target.exists() else b""
    except OSError as exc:
        raise OutputError(target, exc.strerror or str(exc), exc.errno) from None
    if before and not before.endswith(b"\n"):
        raise OutputError(target, "its last line is not whole, so no line is added to it")
    return write_bytes(target, before + line.encode("utf-8") + b"\n")


def copy_file(source: str | os.PathLike[str], target: str | os.PathLike[str]) -> Path:
    """Copy ``source`` to ``target`` atomically (the target's folder is created)."""
    Path(target).parent.mkdir(parents=True, exist_ok=True)
    return write_bytes(target, Path(source).read_bytes())


#: the name of a writer's temporary beside its target: `.TARGET.` and mkstemp's 8 characters
_TEMPORARY_NAME = re.compile(r"\..+\.[a-z0-9_]{8}")


def leftover_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """The writers' temporaries anywhere under ``folder``: what a process killed mid-write
    (a SIGKILL runs no clean-up) leaves behind, for the folder's owner to remove."""
    found = []
    for path in sorted(Path(folder).rglob(".*")):
        if path.is_file() and not path.is_symlink() and _TEMPORARY_NAME.fullmatch(path.name):
            found.append(path)
    return found


def _write(
    path: str | os.PathLike[str], fill: Callable[[IO[bytes]], object], durable: bool = True
) -> Path:
    """Write through a temporary file in the target's folder, then rename it into place.

    A target that is a symbolic link is replaced by the file, never written through. A
    failure is an `OutputError` naming the target, not the temporary.
    """
    target = Path(path)
    folder = target.parent
    try:
        fd, temporary = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.")
    except OSError as exc:
        raise OutputError(target, exc.strerror or str(exc), exc.errno) from None
    with temporary_file(temporary):
        try:
            os.fchmod(fd, 0o666 & ~_umask())
            with os.fdopen(fd, "wb") as handle:
                fill(handle)
                handle.flush()
                if durable:
                    os.fsync(handle.fileno())
            os.replace(temporary, target)
        except BaseException as exc:
            Path(temporary).unlink(missing_ok=True)
            if isinstance(exc, OSError) and not isinstance(exc, OutputError):
                raise OutputError(target, exc.strerror or str(exc), exc.errno) from None
            raise
    if durable:
        _fsync_folder(folder)
    for written in _recorders:
        written.append(target)
    return target


def _fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable (where the system lets a folder be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _umask() -> int:
    """The process's file-creation mask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
