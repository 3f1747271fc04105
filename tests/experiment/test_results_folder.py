"""A results folder belongs to one run at a time and describes one run: it is refused when
it is a user's own (unless forced), when a link inside it leads out, and while another run
holds it; the files an earlier run wrote that this one does not are removed; the
manifest names the run and lists what it wrote."""

from __future__ import annotations

import json
import multiprocessing
import os
from pathlib import Path

import pytest
from helpers import run_cli_process

from atepomdp import _io
from atepomdp.errors import ExperimentError
from atepomdp.experiment.folder import LOCK_NAME, MANIFEST_NAME, claim


def written(out: Path, *names: str) -> list[Path]:
    """Write small files under ``out`` through the atomic writer; their paths."""
    paths = []
    for name in names:
        path = out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        paths.append(_io.write_text(path, name))
    return paths


def test_a_new_folder_gets_a_manifest(tmp_path: Path) -> None:
    """What a run wrote inside the folder is listed; what it wrote elsewhere is not."""
    out = tmp_path / "out"
    with claim(out) as held:
        files = written(out, "report.md", "tables/a.csv") + written(tmp_path, "elsewhere.txt")
        assert held.finish(files, {"command": "test"}) == []
    record = json.loads((out / MANIFEST_NAME).read_text())
    assert record["files"] == ["report.md", "tables/a.csv"]
    assert record["command"] == "test"


def test_stale_files_are_removed(tmp_path: Path) -> None:
    """A second run that no longer writes tables/b.csv removes it (and its empty folder);
    a file no manifest listed (the user's) stays."""
    out = tmp_path / "out"
    with claim(out) as held:
        held.finish(written(out, "report.md", "tables/a.csv", "old/b.csv"), {})
    (out / "notes.txt").write_text("mine")
    with claim(out) as held:
        removed = held.finish(written(out, "report.md", "tables/a.csv"), {})
    assert removed == ["old/b.csv"]
    assert not (out / "old").exists()
    assert (out / "notes.txt").read_text() == "mine"
    assert json.loads((out / MANIFEST_NAME).read_text())["removed"] == ["old/b.csv"]


def test_a_manifest_cannot_lead_a_removal_outside(tmp_path: Path) -> None:
    """A manifest listing `../victim` or an absolute path removes neither."""
    out = tmp_path / "out"
    with claim(out) as held:
        held.finish(written(out, "report.md"), {})
    victim = tmp_path / "victim"
    victim.write_text("keep")
    record = json.loads((out / MANIFEST_NAME).read_text())
    record["files"] += ["../victim", str(victim)]
    (out / MANIFEST_NAME).write_text(json.dumps(record))
    with claim(out) as held:
        held.finish(written(out, "report.md"), {})
    assert victim.read_text() == "keep"


def test_a_users_folder_is_refused_unless_forced(tmp_path: Path) -> None:
    """A folder with files and no manifest of ours: refused; with force, used, and the
    user's file is left alone unless the run writes one of the same name."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "report.md").write_text("my own report")
    with pytest.raises(ExperimentError, match="was not made by `atepomdp reproduce`"), claim(out):
        pass
    assert (out / "report.md").read_text() == "my own report"
    with claim(out, force=True) as held:
        held.finish(written(out, "tables/a.csv"), {})
    assert (out / "report.md").read_text() == "my own report"
    with claim(out) as held:  # ours now
        held.finish([], {})


def test_a_run_killed_before_its_end_resumes_without_force(tmp_path: Path) -> None:
    """A run that wrote results but never finished (killed): the folder is still ours."""
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt), claim(out):
        written(out, "runs/a.csv")
        raise KeyboardInterrupt
    assert json.loads((out / MANIFEST_NAME).read_text())["state"] == "unfinished"
    with claim(out) as held:
        held.finish(written(out, "runs/a.csv", "report.md"), {})
    assert json.loads((out / MANIFEST_NAME).read_text())["state"] == "finished"


def test_an_empty_folder_is_taken(tmp_path: Path) -> None:
    """An existing empty folder needs no force."""
    (tmp_path / "empty").mkdir()
    with claim(tmp_path / "empty") as held:
        held.finish([], {})


def test_a_link_to_a_folder_inside_is_refused(tmp_path: Path) -> None:
    """OUT/figures leading to another folder: refused before anything is written there."""
    out = tmp_path / "out"
    with claim(out) as held:
        held.finish(written(out, "report.md"), {})
    victim = tmp_path / "victim"
    victim.mkdir()
    (out / "runs" / "x").mkdir(parents=True)
    os.symlink(victim, out / "runs" / "x" / "figures")
    with pytest.raises(ExperimentError, match="symbolic link to a folder"), claim(out):
        pass
    assert list(victim.iterdir()) == []


def test_a_link_to_a_file_is_replaced_not_written_through(tmp_path: Path) -> None:
    """A planted link at an output's name: the output replaces the link, the file it
    pointed at keeps its bytes (a run once wrote PNG data into such a victim)."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(victim, out / "report.md")
    _io.write_text(out / "report.md", "the report")
    assert victim.read_text() == "precious"
    assert not (out / "report.md").is_symlink()
    assert (out / "report.md").read_text() == "the report"


def _try_claim(out: str, queue: multiprocessing.Queue) -> None:
    """In another process: claim the folder; what happened."""
    try:
        with claim(Path(out)):
            queue.put("claimed")
    except ExperimentError as exc:
        queue.put(str(exc))


def test_a_second_run_into_the_same_folder_stops(tmp_path: Path) -> None:
    """While one process holds the folder another is refused at once, with a message
    naming the holder; once it is released (however the holder ended), it can be taken."""
    out = tmp_path / "out"
    context = multiprocessing.get_context("fork")
    with claim(out):
        queue = context.Queue()
        other = context.Process(target=_try_claim, args=(str(out), queue))
        other.start()
        said = queue.get(timeout=30)
        other.join(timeout=30)
    assert "another `atepomdp reproduce`" in said and f"(process {os.getpid()})" in said
    queue = context.Queue()
    other = context.Process(target=_try_claim, args=(str(out), queue))
    other.start()
    assert queue.get(timeout=30) == "claimed"
    other.join(timeout=30)
    assert (out / LOCK_NAME).is_file()


@pytest.mark.slow
def test_reproduce_owns_its_folder(tmp_path: Path) -> None:
    """The command: refuses a user's folder in one line; with --force it runs, and a
    second run that sweeps fewer collision costs removes the first's results of the
    costs it no longer runs."""
    out = tmp_path / "results"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    env = {"ATEPOMDP_CACHE": str(tmp_path / "cache")}
    args = ["reproduce", "--out", str(out), "--layouts", "sample", "--episodes", "1"]
    args += ["--no-location-study"]
    refused = run_cli_process([*args, "--collision-costs", "0,1"], env=env)
    assert refused.returncode == 1 and "--force" in refused.stderr
    assert "Traceback" not in refused.stderr
    done = run_cli_process([*args, "--collision-costs", "0,1", "--force"], env=env)
    assert done.returncode == 0, done.stderr
    first = json.loads((out / MANIFEST_NAME).read_text())["files"]
    assert any(name.endswith("/c0.csv") for name in first) and "notes.txt" not in first
    done = run_cli_process([*args, "--collision-costs", "1"], env=env)
    assert done.returncode == 0, done.stderr
    record = json.loads((out / MANIFEST_NAME).read_text())
    assert record["removed"] and all(name.endswith("/c0.csv") for name in record["removed"])
    assert not [p for p in out.rglob("c0.csv")]
    assert all((out / name).is_file() for name in record["files"])
    assert record["plan"]["collision_costs"] == [1]
    assert (out / "notes.txt").read_text() == "mine"


def test_a_killed_writers_temporaries_are_removed_by_the_next_run(tmp_path: Path) -> None:
    """A SIGKILL mid-write leaves the atomic writer's temporary (made here as the writer
    makes it, by mkstemp beside its target); the next run into the folder removes it and
    keeps every other file, dotfiles of the same look but not the writer's included."""
    import tempfile

    out = tmp_path / "out"
    with claim(out) as held:
        held.finish(written(out, "figures/a.png"), {"command": "test"})
    fd, left = tempfile.mkstemp(dir=out / "figures", prefix=".fidelity-z.png.")
    os.close(fd)
    kept = [out / ".notes", out / "figures" / ".a.png.too-long-to-be-ours"]
    for path in kept:
        path.write_text("mine")
    with claim(out):
        assert not Path(left).exists()
        assert all(path.read_text() == "mine" for path in kept)
        assert (out / "figures" / "a.png").is_file()
