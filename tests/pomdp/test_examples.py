"""The project's own small models: valid, as their published definitions say (entries
worked out by hand here), written to tests/data/problems byte for byte as the generator
writes them, and read by the vendored solver."""

from __future__ import annotations

import doctest
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import PROBLEMS, REPO, problem_files

import atepomdp.formats.pomdp_read
import atepomdp.formats.pomdp_write
import atepomdp.pomdp.examples
import atepomdp.pomdp.model
from atepomdp.errors import ModelError
from atepomdp.formats import read_pomdp
from atepomdp.pomdp.examples import EXAMPLES, cheese_maze, corridor, maze_4x3, shuttle, tiger


@pytest.mark.parametrize(
    "module",
    [
        atepomdp.pomdp.model,
        atepomdp.pomdp.examples,
        atepomdp.formats.pomdp_read,
        atepomdp.formats.pomdp_write,
    ],
    ids=lambda m: m.__name__,
)
def test_doctests(module) -> None:
    """The examples in the docstrings run as written."""
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


def test_the_script_writes_the_problem_files_byte_for_byte(tmp_path: Path) -> None:
    """tests/data/problems holds exactly what `scripts/write_examples.py` writes (run it
    again after changing an example), one file per example, each path printed."""
    done = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "write_examples.py"), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    written = sorted((tmp_path / "out").iterdir())
    assert [p.name for p in written] == sorted(f"{name}.POMDP" for name in EXAMPLES)
    assert [p.name for p in written] == [p.name for p in problem_files()]
    assert sorted(Path(line).name for line in done.stdout.splitlines()) == [p.name for p in written]
    for path in written:
        assert path.read_bytes() == (PROBLEMS / path.name).read_bytes(), (
            f"{path.name} is stale: run scripts/write_examples.py tests/data/problems"
        )


@pytest.mark.parametrize("path", problem_files(), ids=lambda p: p.stem)
def test_every_problem_reads_back_as_its_model(path: Path) -> None:
    """Each file is a proper POMDP whose arrays are exactly its example's, and its header
    says where it comes from."""
    ours = EXAMPLES[path.stem]()
    back = read_pomdp(path)
    back.validate()
    for key in ("states", "actions", "observations", "discount", "header"):
        assert getattr(back, key) == getattr(ours, key), key
    for key in ("T", "O", "R", "start"):
        np.testing.assert_array_equal(getattr(back, key), getattr(ours, key), err_msg=key)
    assert back.header[-1] == atepomdp.pomdp.examples.WRITTEN_BY


@pytest.mark.parametrize("path", problem_files(), ids=lambda p: p.stem)
def test_the_vendored_solver_reads_every_problem(solver_binary_asan: Path, path: Path) -> None:
    """`pomdp-solve -parse_only true` accepts each file, with its sizes, and no sanitizer
    report."""
    done = subprocess.run(
        [str(solver_binary_asan), "-pomdp", str(path), "-parse_only", "true"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "Sanitizer" not in done.stderr and "runtime error" not in done.stderr
    model = EXAMPLES[path.stem]()
    for key, count in (
        ("states", model.n_states),
        ("actions", model.n_actions),
        ("observations", model.n_observations),
    ):
        assert f"\n{key}: {count}\n" in f"\n{done.stdout}", key


def test_tiger_as_published() -> None:
    """Listening costs 1 and is right 85% of the time; the right door pays 10, the
    tiger's door costs 100; opening resets the tiger uniformly."""
    m = tiger()
    assert m.discount == 0.75 and tiger(0.95).discount == 0.95
    np.testing.assert_array_equal(m.T[0], np.eye(2))
    np.testing.assert_array_equal(m.T[1:], np.full((2, 2, 2), 0.5))
    np.testing.assert_array_equal(m.O[0], [[0.85, 0.15], [0.15, 0.85]])
    np.testing.assert_array_equal(m.O[1:], np.full((2, 2, 2), 0.5))
    np.testing.assert_array_equal(m.R, [[-1, -1], [-100, 10], [10, -100]])
    np.testing.assert_array_equal(m.start, [0.5, 0.5])


def test_maze_4x3_as_published() -> None:
    """Moves: 0.8 ahead, 0.1 to each side, bumping stays; exits restart uniformly; the
    walls west and east are sensed; -0.04 a step, +1 and -1 in the exits."""
    m = maze_4x3()
    m.validate()
    cell = {name: m.state_index(name) for name in m.states}
    north, east = m.action_index("north"), m.action_index("east")
    # from (1, 1) north: (1, 2) ahead, (2, 1) to the east, the west edge bumps back
    row = m.T[north, cell["cell-1-1"]]
    assert (row[cell["cell-1-2"]], row[cell["cell-2-1"]], row[cell["cell-1-1"]]) == (0.8, 0.1, 0.1)
    assert row.sum() == 1.0
    # from (1, 2) east the obstacle bumps back; the sides go to (1, 3) and (1, 1)
    row = m.T[east, cell["cell-1-2"]]
    assert (row[cell["cell-1-2"]], row[cell["cell-1-3"]], row[cell["cell-1-1"]]) == (0.8, 0.1, 0.1)
    # (3, 3) east reaches the +1 exit with 0.8
    assert m.T[east, cell["cell-3-3"], cell["cell-4-3"]] == 0.8
    inner = [cell[n] for n in m.states if n not in ("cell-4-3", "cell-4-2")]
    for exit_cell in ("cell-4-3", "cell-4-2"):
        np.testing.assert_allclose(m.T[:, cell[exit_cell], inner], 1 / 9)
    seen = {name: m.observations[int(np.argmax(m.O[0, i]))] for name, i in cell.items()}
    assert seen == {
        "cell-1-3": "west", "cell-2-3": "neither", "cell-3-3": "neither", "cell-4-3": "good",
        "cell-1-2": "both", "cell-3-2": "west", "cell-4-2": "bad",
        "cell-1-1": "west", "cell-2-1": "neither", "cell-3-1": "neither", "cell-4-1": "east",
    }  # fmt: skip
    assert np.all(m.O.max(axis=2) == 1.0)  # the sensors do not err
    assert set(m.R[:, inner].ravel()) == {-0.04}
    assert (
        list(m.R[:, cell["cell-4-3"]]) == [1.0] * 4 and list(m.R[:, cell["cell-4-2"]]) == [-1.0] * 4
    )
    np.testing.assert_allclose(m.start[inner], 1 / 9)


def test_cheese_maze_as_published() -> None:
    """Five corridor cells, three dead ends two deep, the cheese at the foot of the middle
    one; the dead ends' cells look alike; reaching the cheese pays 1, then a restart."""
    m = cheese_maze()
    m.validate()
    assert (m.n_states, m.n_actions, m.n_observations) == (11, 4, 7)
    s = {name: m.state_index(name) for name in m.states}
    south, west = m.action_index("south"), m.action_index("west")
    assert m.T[south, s["r1c2"], s["cheese"]] == 1.0
    assert m.T[west, s["r0c0"], s["r0c0"]] == 1.0  # into the wall: stays
    assert m.T[south, s["r0c1"], s["r0c1"]] == 1.0
    looks = {name: m.observations[int(np.argmax(m.O[0, i]))] for name, i in s.items()}
    assert looks["r1c0"] == looks["r1c2"] == looks["r1c4"] == "walls-ew"
    assert looks["r2c0"] == looks["r2c4"] == "walls-esw"
    assert looks["r0c1"] == looks["r0c3"] == "walls-ns"
    assert looks["cheese"] == "cheese" and looks["r0c2"] == "walls-n"
    expected_R = np.zeros((4, 11))
    expected_R[south, s["r1c2"]] = 1.0
    np.testing.assert_array_equal(m.R, expected_R)
    others = [i for name, i in s.items() if name != "cheese"]
    np.testing.assert_allclose(m.T[:, s["cheese"], others], 0.1)
    np.testing.assert_allclose(m.start[others], 0.1)


def test_shuttle_as_published() -> None:
    """Docking (backing in) at the least recently visited station pays 10 and makes it the
    most recently visited; going forward into a station costs 3; the views never tell
    the stations apart."""
    m = shuttle()
    m.validate()
    s = {name: m.state_index(name) for name in m.states}
    forward, turn, backup = (m.action_index(a) for a in ("go-forward", "turn-around", "backup"))
    assert m.T[backup, s["back-lrv"], s["docked-lrv"]] == 0.8
    assert m.T[backup, s["back-lrv"], s["back-lrv"]] == 0.2
    assert m.T[forward, s["docked-lrv"], s["back-mrv"]] == 1.0  # now the mrv station
    assert m.T[turn, s["docked-mrv"], s["front-mrv"]] == 1.0
    assert m.T[forward, s["back-mrv"], s["space-lrv"]] == 0.8
    assert m.T[backup, s["space-lrv"], s["back-mrv"]] == 0.8
    expected_R = np.zeros((3, 8))
    expected_R[backup, s["back-lrv"]] = 10 * 0.8
    expected_R[forward, [s["front-lrv"], s["front-mrv"]]] = -3.0
    np.testing.assert_array_equal(m.R, expected_R)
    for x in ("docked", "front", "back", "space"):
        np.testing.assert_array_equal(m.O[:, s[f"{x}-lrv"]], m.O[:, s[f"{x}-mrv"]])


def test_corridor_moves_sees_and_pays_as_documented() -> None:
    """Three cells between two goals: the arrays, entry by entry."""
    m = corridor(cells=3, left_reward=1.0, right_reward=2.0)
    m.validate()
    left, right = m.action_index("left"), m.action_index("right")
    s = {name: m.state_index(name) for name in m.states}
    assert m.T[left, s["cell-1"], s["left-goal"]] == 1.0
    assert m.T[right, s["cell-1"], s["cell-2"]] == 1.0
    assert m.T[right, s["cell-3"], s["right-goal"]] == 1.0
    np.testing.assert_array_equal(m.T[left, s["right-goal"]], [0, 1 / 3, 1 / 3, 1 / 3, 0])
    goal, seen = m.observation_index("goal"), m.observation_index("corridor")
    assert m.O[left, s["left-goal"], goal] == 1.0 and m.O[right, s["cell-2"], seen] == 1.0
    expected_R = np.zeros((2, 5))
    expected_R[left, s["cell-1"]] = 1.0
    expected_R[right, s["cell-3"]] = 2.0
    np.testing.assert_array_equal(m.R, expected_R)
    np.testing.assert_array_equal(m.start, [0, 1 / 3, 1 / 3, 1 / 3, 0])


def test_one_cell_corridor_pays_both_ways() -> None:
    """With one cell, both goals are one step away."""
    m = corridor(cells=1, left_reward=1.0, right_reward=2.0)
    m.validate()
    np.testing.assert_array_equal(m.R[:, 1], [1.0, 2.0])
    with pytest.raises(ModelError, match="at least one cell"):
        corridor(cells=0)


@pytest.mark.reference
@pytest.mark.parametrize(("ours", "theirs"), [("tiger", "tiger.aaai"), ("tiger-95", "tiger.95")])
def test_tiger_is_the_reference_tiger(reference_dir: Path, ours: str, theirs: str) -> None:
    """Our tigers have the arrays of the original pomdp-solve's tiger files."""
    mine = EXAMPLES[ours]()
    other = read_pomdp(reference_dir / "problems" / f"{theirs}.POMDP")
    for key in ("states", "actions", "observations", "discount"):
        assert getattr(mine, key) == getattr(other, key)
    for key in ("T", "O", "R", "start"):
        np.testing.assert_array_equal(getattr(mine, key), getattr(other, key))
