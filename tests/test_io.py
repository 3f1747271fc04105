"""The one atomic writer: a whole new file or the old one, no temporary left behind, the
usual permissions; a failure names the file asked for, never the temporary it went through;
a block's writes can be listed; two writers of one file never share a temporary name."""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

import pytest

from atepomdp import _io
from atepomdp.errors import AtepomdpError, OutputError


def test_write_atomic_replaces_whole_file_and_leaves_no_temp(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old")
    _io.write_text(target, "new text")
    assert target.read_text() == "new text"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_write_atomic_keeps_old_file_when_writing_fails(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(TypeError):
        _io.write_text(target, 42)  # type: ignore[arg-type]
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_write_atomic_gives_the_usual_permissions(tmp_path: Path) -> None:
    previous = os.umask(0o022)
    try:
        _io.write_text(tmp_path / "f.alpha", "0\n1 \n\n")
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "f.alpha").stat().st_mode) == 0o644


@pytest.mark.parametrize(
    "target",
    ["missing-folder/report.md", "/proc/self/report.md"],
    ids=["no-folder", "unwritable-folder"],
)
def test_a_failed_write_names_the_target(target: str, tmp_path: Path) -> None:
    """The error is an AtepomdpError (one line on the command line) naming the target."""
    path = Path(target) if target.startswith("/") else tmp_path / target
    with pytest.raises(OutputError) as failed:
        _io.write_text(path, "text")
    message = str(failed.value)
    assert message.startswith(f"cannot write {path}: ")
    assert f".{path.name}." not in message
    assert isinstance(failed.value, AtepomdpError) and isinstance(failed.value, OSError)


def test_a_failed_fill_leaves_no_temporary(tmp_path: Path) -> None:
    """A figure that fails half-way: no file, no hidden temporary."""

    class Broken:
        def savefig(self, handle, **_):
            handle.write(b"half a picture")
            raise RuntimeError("no more")

    with pytest.raises(RuntimeError):
        _io.write_png(tmp_path / "fig.png", Broken())  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_writing_over_a_folder_names_it(tmp_path: Path) -> None:
    """A folder where the file should go: an OutputError, and the folder is untouched."""
    (tmp_path / "report.md").mkdir()
    with pytest.raises(OutputError, match=r"report\.md: "):
        _io.write_text(tmp_path / "report.md", "text")
    assert (tmp_path / "report.md").is_dir()
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]


def test_recording_lists_what_a_block_wrote(tmp_path: Path) -> None:
    """Every write inside the block, in order; none from outside it."""
    _io.write_text(tmp_path / "before.txt", "x")
    with _io.recording() as written:
        _io.write_text(tmp_path / "a.txt", "a")
        _io.write_bytes(tmp_path / "b.bin", b"b")
    _io.write_text(tmp_path / "after.txt", "x")
    assert written == [tmp_path / "a.txt", tmp_path / "b.bin"]


def test_concurrent_writers_of_one_file(tmp_path: Path) -> None:
    """Eight threads writing one file 50 times each: every write whole, no temporary."""
    target = tmp_path / "shared.txt"
    texts = [f"{k}\n" * 5000 for k in range(8)]

    def write(text: str) -> None:
        for _ in range(50):
            _io.write_text(target, text)

    threads = [threading.Thread(target=write, args=(t,)) for t in texts]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert target.read_text() in texts
    assert [p.name for p in tmp_path.iterdir()] == ["shared.txt"]


def test_a_durable_write_syncs_and_a_checked_one_does_not(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """By default the file and its folder reach the disk before the call returns; with
    ``durable=False`` neither sync runs, and the write is still whole and atomic."""
    synced: list[int] = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real(fd))[1])
    _io.write_text(tmp_path / "kept.txt", "durable")
    assert len(synced) == 2  # the file, then the folder's new entry
    synced.clear()
    target = tmp_path / "checked.txt"
    target.write_text("old")
    _io.write_text(target, "checked on reading", durable=False)
    assert synced == []
    assert target.read_text() == "checked on reading"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checked.txt", "kept.txt"]
