"""Figures drawn by worker processes: the same files as drawn here, in the same order,
and counted as this process's own writes (a results folder's manifest lists them)."""

from __future__ import annotations

from pathlib import Path

from atepomdp import _io
from atepomdp.report.build import draw_all
from atepomdp.report.pictures import layout_pictures


def test_workers_draw_the_same_pictures_and_they_are_recorded(tmp_path: Path) -> None:
    names = ["sample", "two-starts", "5x5b"]
    here, there = tmp_path / "here", tmp_path / "there"
    alone = draw_all([(layout_pictures, (name, here)) for name in names], jobs=1)
    with _io.recording() as written:
        shared = draw_all([(layout_pictures, (name, there)) for name in names], jobs=2)
    assert [[p.name for p in ps] for ps in shared] == [[p.name for p in ps] for ps in alone]
    assert [p.name for p in shared[0]] == ["sample.png", "sample-trajectories.png"]
    for ours, theirs in zip(alone, shared, strict=True):
        for a, b in zip(ours, theirs, strict=True):
            assert a.read_bytes() == b.read_bytes(), b.name
    assert sorted(written) == sorted(p for ps in shared for p in ps)
