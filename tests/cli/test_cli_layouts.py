"""`atepomdp layouts` and `atepomdp show`: what they print, the PNG, and exit codes."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import run_cli

from atepomdp import layouts


def test_layouts_lists_every_layout() -> None:
    """One line per shipped layout with its size, starts and objects."""
    rc, out, err = run_cli(["layouts"])
    assert rc == 0, err
    lines = {line.split()[0]: line.split() for line in out.splitlines()[1:]}
    assert sorted(lines) == sorted(layouts.names())
    assert lines["sample"][1:7] == ["5x5", "H", "A", "B", "C", "D"]
    assert lines["7x7"][1:9] == ["7x7", "H", "A", "B", "C", "D", "E", "F"]
    assert lines["two-starts"][1:4] == ["5x5", "H1", "H2"]


def test_layouts_paths_point_at_files() -> None:
    """`--paths` prints each layout's file, and the files exist."""
    rc, out, _ = run_cli(["layouts", "--paths"])
    assert rc == 0
    paths = [Path(line.strip()) for line in out.splitlines() if line.startswith("    ")]
    assert len(paths) == len(layouts.names())
    assert all(p.is_file() and p.suffix == ".txt" for p in paths)


@pytest.mark.parametrize("command", ["layouts", "show"])
def test_help(command: str) -> None:
    """`--help` on each command exits 0 and describes it."""
    rc, out, _ = run_cli([command, "--help"])
    assert rc == 0
    assert f"Usage: atepomdp {command}" in out


def test_show_sample() -> None:
    """The grid rows, then every perspective with its trajectories."""
    rc, out, err = run_cli(["show", "sample"])
    assert rc == 0, err
    lines = out.splitlines()
    assert "0  A . . . B" in lines
    assert "2  . . H . ." in lines
    for p in "HABCD":
        assert any(line.startswith(f"perspective {p} ") for line in lines)
    assert "  -> A  5 actions: left left up up collect" in lines
    assert "  -> D  9 actions: right right right right down down down down collect" in lines


def test_show_one_perspective() -> None:
    """`--perspective A` prints only A's trajectories (to B, C and D)."""
    rc, out, _ = run_cli(["show", "sample", "--perspective", "A"])
    assert rc == 0
    assert [line for line in out.splitlines() if line.startswith("perspective")] == [
        "perspective A (after collecting A, row 0 col 0):"
    ]
    assert sum(" actions: " in line for line in out.splitlines()) == 3


def test_show_grid_only() -> None:
    """`--grid-only` prints the grid and no trajectories."""
    rc, out, _ = run_cli(["show", "6x6", "--grid-only"])
    assert rc == 0
    assert "perspective" not in out
    row = " ".join(layouts.load("6x6").grid_lines()[2])
    assert f"2  {row}" in out.splitlines()


def test_show_png(tmp_path: Path) -> None:
    """`--png FILE` writes a PNG and says so."""
    target = tmp_path / "sample.png"
    rc, out, err = run_cli(["show", "sample", "-p", "H", "--png", str(target)])
    assert rc == 0, err
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {target}" in out


def test_show_user_file_with_stated_trajectory(tmp_path: Path) -> None:
    """A user's file loads by path; a stated trajectory is marked as such."""
    path = tmp_path / "mine.txt"
    path.write_text("A.H.B\ntrajectory H A: left left collect\n")
    rc, out, err = run_cli(["show", str(path)])
    assert rc == 0, err
    assert "  -> A  3 actions: left left collect  [stated in the layout]" in out.splitlines()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["show", "nope"], "shipped layout (sample, 5x5a"),
        (["show", "sample", "-p", "Q"], "'Q' is not a perspective of sample (H, A, B, C, D)"),
        (["show"], "Missing argument 'LAYOUT'"),
        (["show", "sample", "--png", "/no/such/folder/x.png"], "existing folder"),
        (["layouts", "--bogus"], "No such option"),
    ],
)
def test_usage_errors_exit_2(args: list[str], words: str) -> None:
    """Mistakes in the command line: exit 2, a message, no traceback."""
    rc, out, err = run_cli(args)
    assert rc == 2
    assert words in err
    assert "Traceback" not in err + out


def test_broken_layout_file_exits_1(tmp_path: Path) -> None:
    """A layout file with a bad character: exit 1 with FILE:LINE:COL, no traceback."""
    path = tmp_path / "broken.txt"
    path.write_text("A.H\n.x.\n")
    rc, _, err = run_cli(["show", str(path)])
    assert rc == 1
    assert f"{path}:2:2: unknown character 'x'" in err
    assert "Traceback" not in err
