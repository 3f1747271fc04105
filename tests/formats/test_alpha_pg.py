"""The `.alpha` / `.pg` readers and writers, on the vendored solver's files for our
problems, on hand-written bad files (every error located) and (the optional reference
suite) on the original pomdp-solve's files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import problem_files, run_solver

from atepomdp.errors import SolverFileError
from atepomdp.formats.alpha import format_alpha, read_alpha, write_alpha
from atepomdp.formats.pg import read_pg
from atepomdp.pomdp.policy import IMPOSSIBLE, AlphaVectors


@pytest.fixture(scope="module")
def solver_outputs(solver_binary: Path, tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """The vendored solver's `.alpha` files (each with its `.pg`) for every one of our
    problems at horizon 3, per epoch."""
    folder = tmp_path_factory.mktemp("outputs")
    for path in problem_files():
        argv = [str(solver_binary), "-pomdp", str(path), "-o", str(folder / path.stem)]
        proc, _ = run_solver([*argv, "-horizon", "3", "-save_all", "true"], folder)
        assert proc.returncode == 0, proc.stderr
    return sorted(folder.glob("*.alpha*"))


def _numbers(path: Path) -> list[str]:
    """The whitespace-separated tokens of a file, read here without the package."""
    return path.read_text().split()


def test_reads_every_alpha_and_pg_the_solver_writes(solver_outputs: list[Path]) -> None:
    """Each `.alpha` reads as the numbers its text holds (action, then |S| values, per
    vector); its `.pg` has one row per vector, in order, with the same actions."""
    assert len(solver_outputs) >= 4 * len(problem_files())
    for path in solver_outputs:
        alpha = read_alpha(path)
        tokens = _numbers(path)
        width = 1 + alpha.n_states
        assert len(tokens) == width * len(alpha.actions), path
        rows = np.array(tokens, dtype=float).reshape(-1, width)
        np.testing.assert_array_equal(alpha.actions, rows[:, 0].astype(int))
        np.testing.assert_array_equal(alpha.vectors, rows[:, 1:])
        pg = read_pg(path.with_name(path.name.replace(".alpha", ".pg")))
        assert len(pg.nodes) == len(alpha.actions), path
        np.testing.assert_array_equal(pg.actions, alpha.actions)
        np.testing.assert_array_equal(pg.nodes, np.arange(len(pg.nodes)))


def test_values_are_the_bits_float_reads(solver_outputs: list[Path], tmp_path: Path) -> None:
    """Each value is the double Python's float() makes of its token, bit for bit: on the
    solver's files and on random doubles printed with 25 decimals and shortest round-trip."""
    rng = np.random.default_rng(5)
    doubles = rng.normal(scale=1e3, size=(40, 9)) * 10.0 ** rng.integers(-12, 12, size=(40, 9))
    printed = tmp_path / "random.alpha"
    printed.write_text(
        "".join(
            f"{i % 4}\n" + " ".join(f"{v:.25f}" if i % 2 else repr(float(v)) for v in row) + "\n\n"
            for i, row in enumerate(doubles)
        )
    )
    for path in [*solver_outputs, printed]:
        tokens = _numbers(path)
        alpha = read_alpha(path)
        width = 1 + alpha.n_states
        expected = np.array([float(t) for i, t in enumerate(tokens) if i % width])
        assert alpha.vectors.tobytes() == expected.tobytes(), path
    assert read_alpha(printed).vectors.tobytes() != np.zeros((40, 9)).tobytes()


def test_write_alpha_gives_the_solvers_text_back(
    solver_outputs: list[Path], tmp_path: Path
) -> None:
    """The solver prints `%.25f` values: reading and writing again gives its file back."""
    for path in solver_outputs:
        write_alpha(tmp_path / "again.alpha", read_alpha(path))
        assert (tmp_path / "again.alpha").read_text() == path.read_text(), path


def test_dash_and_x_are_impossible(tmp_path: Path) -> None:
    path = tmp_path / "g.pg"
    path.write_text("0 3  3 - \n1 2  X 0 \n")
    pg = read_pg(path)
    np.testing.assert_array_equal(pg.successors, [[3, IMPOSSIBLE], [IMPOSSIBLE, 0]])
    np.testing.assert_array_equal(pg.actions, [3, 2])


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("0\n1.0 2.0\n\n1\n", 4, 1, "action index without a vector"),
        ("0\n1.0 2.0\n\n1\n1.0\n", 5, 1, "1 values, the first had 2"),
        ("0 1\n1.0\n", 1, 1, "one action index"),
        ("x\n1.0\n", 1, 1, "not an integer"),
        ("0\n1.0 abc\n", 2, 5, "not a number"),
        ("\n\n", 1, 1, "no vectors"),
        ("0\n1.0 1e400\n", 2, 5, "not finite"),
        ("0\n1.0 nan\n", 2, 5, "not finite"),
        ("0\n1.0 1_0\n\n1\n1.0 2.0 3.0\n", 5, 1, "3 values, the first had 2"),
        ("-1\n1.0\n", 1, 1, "out of range"),
    ],
)
def test_bad_alpha_files_are_located(
    tmp_path: Path, text: str, line: int, column: int, message: str
) -> None:
    path = tmp_path / "bad.alpha"
    path.write_text(text)
    with pytest.raises(SolverFileError, match=message) as caught:
        read_alpha(path)
    assert (caught.value.file, caught.value.line, caught.value.column) == (str(path), line, column)
    assert str(caught.value).startswith(f"{path}:{line}:{column}: ")


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("0\n", 1, "expected `node action successors"),
        ("0 1 2 3\n1 0 2\n", 2, "1 successors, the first had 2"),
        ("0 1 two 3\n", 1, "not an integer"),
        ("", 1, "no policy-graph rows"),
        ("0 1 2 -1\n", 1, "out of range"),
        ("0 1 2 -\n- 1 2 0\n", 2, "not an integer"),
        ("0 1 2 3\n1 0 2 2147483648\n", 2, "out of range"),
        ("0 1 2 1.0\n", 1, "not an integer"),
    ],
)
def test_bad_pg_files_are_located(tmp_path: Path, text: str, line: int, message: str) -> None:
    path = tmp_path / "bad.pg"
    path.write_text(text)
    with pytest.raises(SolverFileError, match=message) as caught:
        read_pg(path)
    assert caught.value.line == line


def test_write_alpha_round_trips_exactly(tmp_path: Path) -> None:
    rng = np.random.default_rng(11)
    alpha = AlphaVectors(np.array([2, 0, 1]), rng.normal(scale=50, size=(3, 7)))
    path = tmp_path / "v.alpha"
    write_alpha(path, alpha)
    back = read_alpha(path)
    np.testing.assert_array_equal(back.actions, alpha.actions)
    np.testing.assert_allclose(back.vectors, alpha.vectors, rtol=0, atol=1e-12)
    # the original's layout: action line, values each followed by a space, blank line
    lines = path.read_text().split("\n")
    assert lines[0] == "2" and lines[1].endswith(" ") and lines[2] == ""
    assert format_alpha(alpha) == path.read_text()


# ---------------------------------------------------------- the optional reference suite


@pytest.mark.reference
def test_reads_every_reference_alpha_and_pg(reference_dir: Path) -> None:
    alphas = sorted((reference_dir / "out").glob("*/*.alpha"))
    assert len(alphas) > 20
    with_pg = [path for path in alphas if path.with_suffix(".pg").is_file()]
    assert len(with_pg) > 20
    for path in alphas:
        alpha = read_alpha(path)
        assert alpha.n_states >= 2, path
        if path not in with_pg:  # out/ate4x5-exact keeps value functions only
            continue
        pg = read_pg(path.with_suffix(".pg"))
        # the .pg has one row per vector, in the same order, with the same actions
        assert len(pg.nodes) == len(alpha.actions), path
        np.testing.assert_array_equal(pg.actions, alpha.actions)
        np.testing.assert_array_equal(pg.nodes, np.arange(len(pg.nodes)))


@pytest.mark.reference
def test_tiger_values_as_printed(reference_dir: Path) -> None:
    alpha = read_alpha(reference_dir / "out" / "tiger.aaai" / "incprune.alpha")
    assert alpha.n_states == 2
    assert len(alpha.actions) == 9
    assert alpha.actions[0] == 1 and alpha.actions[-1] == 2
    assert alpha.vectors[0, 0] == pytest.approx(-98.5499207611357377345484565, abs=1e-12)
    # the listen vector symmetric in both states: V(0.5, 0.5) = 1.9334389852984894...
    assert alpha.values(np.array([0.5, 0.5]))[0] == pytest.approx(1.9334389852984894, abs=1e-12)


@pytest.mark.reference
def test_write_alpha_matches_the_originals_text(reference_dir: Path, tmp_path: Path) -> None:
    # the original prints %.25lf; reading and writing again gives its file back exactly
    source = reference_dir / "out" / "tiger.aaai" / "incprune.alpha"
    write_alpha(tmp_path / "again.alpha", read_alpha(source))
    assert (tmp_path / "again.alpha").read_text() == source.read_text()
