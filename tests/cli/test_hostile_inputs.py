"""What a careless or hostile user types ends in one message and the right exit status,
never a traceback: malformed solver files, odd layouts, out-of-range numbers, budgets and
job counts, a layout name that would lead a write outside its folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from helpers import problem, run_cli_process

from atepomdp.behaviours import MAX_LEARNED_CELLS
from atepomdp.cli.options import MAX_EPISODES

SOLVER_FILES = {
    "junk.alpha": b"\x00\x01\x02garbage\xff\xfe\n",
    "junk.pg": b"\x00\x01\x02garbage\xff\xfe\n",
    "huge-action.alpha": b"100000000000000000000\n1.0 2.0\n\n",
    "negative-action.alpha": b"-1\n1.0 2.0\n\n",
    "nan-value.alpha": b"0\nnan 2.0\n\n",
    "huge-action.pg": b"0 100000000000000000000 0 1\n",
    "negative-action.pg": b"0 -1 0 1\n",
    "huge-node.pg": b"0 0 100000000000000000000 1\n",
}


def one_error(done, code: int = 1) -> str:
    """The run ended with ``code`` and exactly one line on stderr, and no traceback; it."""
    assert done.returncode == code, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 or (code == 2 and lines[-1].startswith("Error:")), done.stderr
    return lines[-1]


@pytest.mark.parametrize("name", sorted(SOLVER_FILES))
def test_inspect_malformed_solver_files(name: str, tmp_path: Path) -> None:
    """Binary junk, an action of 10^20 or -1, a NaN value, a node of 10^20: one located
    error each, exit 1 (with and without the model)."""
    path = tmp_path / name
    path.write_bytes(SOLVER_FILES[name])
    for extra in ([], ["--pomdp", str(problem("tiger"))]):
        line = one_error(run_cli_process(["inspect", str(path), *extra]))
        assert line.startswith(f"Error: {path}")
        if "junk" not in name:
            assert line.startswith(f"Error: {path}:{2 if 'nan' in name else 1}:"), line


def test_show_a_layout_with_one_object(tmp_path: Path) -> None:
    """From the only object there is nothing left to collect: said, not a crash."""
    path = tmp_path / "one.txt"
    path.write_text("name: one\n..A\n.H.\n...\n")
    done = run_cli_process(["show", str(path)])
    assert done.returncode == 0, done.stderr
    assert "perspective A (after collecting A, row 0 col 2):\n  no other object to collect" in (
        done.stdout
    )


@pytest.mark.parametrize(
    "args",
    [
        ["show", "sample", "--seed", "-1"],
        ["build", "sample", "--seed", "-5", "--out", "x"],
        ["simulate", "sample", "--seed", "-5"],
        ["reproduce", "--seed", "-1"],
    ],
    ids=lambda a: a[0],
)
def test_negative_seeds_are_usage_errors(args: list[str], tmp_path: Path) -> None:
    """A seed must be >= 0: a usage error naming the option, exit 2."""
    line = one_error(run_cli_process(args, cwd=tmp_path), code=2)
    assert "'--seed'" in line and ("-1" in line or "-5" in line)


@pytest.mark.parametrize("budget", ["inf", "nan", "-1", "0.01"])
def test_solve_budget_must_be_finite(budget: str, tmp_path: Path) -> None:
    """`--solve-budget inf|nan` once turned every exact solve into the grid silently."""
    line = one_error(run_cli_process(["reproduce", "--solve-budget", budget], cwd=tmp_path), code=2)
    assert "--solve-budget" in line and "finite seconds" in line


@pytest.mark.parametrize("episodes", ["1e9", str(MAX_EPISODES + 1), "0"])
def test_episodes_out_of_range(episodes: str, tmp_path: Path) -> None:
    """`--episodes 1e9` (or a billion) is refused, not run for days."""
    for command in (["reproduce"], ["simulate", "sample"]):
        line = one_error(run_cli_process([*command, "--episodes", episodes], cwd=tmp_path), code=2)
        assert "'--episodes'" in line


def test_collision_costs_messages(tmp_path: Path) -> None:
    """`5..1` is an empty range (said so), `-1..3` a negative cost, `0..100000` too many."""
    said = {
        "5..1": "the range is empty",
        "-1..3": "costs must be >= 0, not -1",
        "0..100000": "at most 1000 costs",
        "a,b": "expected A..B or a comma list",
    }
    for value, text in said.items():
        line = one_error(
            run_cli_process(["reproduce", "--collision-costs", value], cwd=tmp_path), 2
        )
        assert text in line, line


def test_jobs_are_capped_at_the_cores(tmp_path: Path) -> None:
    """`--jobs 1000` forks at most one worker per usable core, and says so."""
    cores = len(os.sched_getaffinity(0))
    model = problem("tiger")
    prefix = tmp_path / "tiger"
    assert run_cli_process(["solve", str(model), "--out", str(prefix)]).returncode == 0
    done = run_cli_process(
        [
            "evaluate",
            str(model),
            str(prefix),
            "--episodes",
            "4",
            "--horizon",
            "3",
            "--jobs",
            "1000",
        ],
    )
    assert done.returncode == 0, done.stderr
    assert f"--jobs 1000 is more than the {cores} usable cores; using {cores}" in done.stderr


@pytest.mark.parametrize("name", ["../../x", "/abs/x", "a b", "x.y"])
def test_layout_names_that_leave_the_folder(name: str, tmp_path: Path) -> None:
    """A layout's name becomes part of file names: only [A-Za-z0-9_-]+ is accepted, with
    its place; nothing is written."""
    path = tmp_path / "evil.txt"
    path.write_text(f"name: {name}\nA.B\n.H.\n")
    out = tmp_path / "deep" / "er" / "out"
    line = one_error(run_cli_process(["build", str(path), "--out", str(out)]))
    assert line.startswith(f"Error: {path}:1:7: bad layout name")
    assert not (tmp_path / "x").exists() and not Path("/abs/x").exists()
    assert not list(tmp_path.rglob("*.POMDP"))


def test_a_layout_with_a_byte_order_mark(tmp_path: Path) -> None:
    """A UTF-8 byte-order mark (some editors write one) is skipped."""
    path = tmp_path / "bom.txt"
    path.write_bytes(b"\xef\xbb\xbfname: bom\nA.B\n.H.\n")
    done = run_cli_process(["show", str(path), "--grid-only"])
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("bom: 2x3 grid")


def test_a_layout_too_large_to_learn(tmp_path: Path) -> None:
    """Q-learning on 100x100 ran for more than 300 s without a word: now one message,
    at once; the same layout with its trajectories stated works."""
    rows = ["." * 100 for _ in range(100)]
    rows[0] = "A" + "." * 98 + "B"
    rows[99] = "." * 99 + "H"
    path = tmp_path / "big.txt"
    path.write_text("name: big\n" + "\n".join(rows) + "\n")
    line = one_error(run_cli_process(["simulate", str(path), "--episodes", "1"], timeout=60))
    assert f"at most {MAX_LEARNED_CELLS} cells" in line and "100x100" in line
    moves = {
        "A": "left " * 99 + "up " * 99,
        "B": "up " * 99,
    }
    lines = [f"trajectory H {t}: {m}collect" for t, m in moves.items()]
    lines += ["trajectory A B: " + "right " * 99 + "collect"]
    lines += ["trajectory B A: " + "left " * 99 + "collect"]
    path.write_text(path.read_text() + "\n".join(lines) + "\n")
    done = run_cli_process(["show", str(path), "-p", "H"], timeout=60)
    assert done.returncode == 0, done.stderr
    assert "-> B 100 actions" in done.stdout
