"""The .POMDP reader: hand-computed arrays, every grammar form, located errors on our own
bad files, and (the optional reference suite) the original pomdp-solve's problems, its
verdicts on bad files and its value of the immediate reward."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from helpers import bad_files, problem, reference_files

from atepomdp.errors import PomdpSyntaxError
from atepomdp.formats.alpha import read_alpha
from atepomdp.formats.pomdp_read import parse_pomdp, read_pomdp
from atepomdp.solver.pomdpsolve import PomdpSolve

PROBLEMS = reference_files("problems/*.POMDP")
MALFORMED = reference_files("malformed/*.POMDP")

TIGER_TEXT = """\
discount: 0.75
values: reward
states: tiger-left tiger-right
actions: listen open-left open-right
observations: tiger-left tiger-right
"""


def original_outputs(reference_dir: Path, stem: str) -> list[str]:
    """Every stdout the original printed for problem ``stem`` (the out/ runs)."""
    return [p.read_text() for p in sorted((reference_dir / "out" / stem).glob("*.stdout"))]


def original_rejected(texts: list[str]) -> tuple[bool, set[int]]:
    """Whether the original refused the file, and the lines its messages name."""
    rejected = any("ERROR" in t and "errors and" in t for t in texts)
    lines = {int(n) for t in texts for n in re.findall(r"ERROR:\s+line (\d+)", t)}
    return rejected, lines


def malformed_verdict(reference_dir: Path, stem: str) -> tuple[bool, set[int]]:
    """The original's verdict on malformed/<stem>.POMDP, from its .stdout or results.txt."""
    stdout = reference_dir / "malformed" / f"{stem}.stdout"
    if stdout.exists():
        text = stdout.read_text()
        if "Solution found" in text:
            return False, set()
        return original_rejected([text])
    results = (reference_dir / "malformed" / "results.txt").read_text()
    section = re.search(
        rf"=== {re.escape(stem)}\.POMDP rc=(\d+)\n(.*?)(?=\n=== |\Z)", results, re.S
    )
    assert section, f"no verdict for {stem} in results.txt"
    lines = {int(n) for n in re.findall(r"ERROR:\s+line (\d+)", section.group(2))}
    return section.group(1) != "0", lines


def assert_tiger(m) -> None:
    """The tiger problem's names and arrays, written out by hand from its definition."""
    assert m.states == ["tiger-left", "tiger-right"]
    assert m.actions == ["listen", "open-left", "open-right"]
    assert m.observations == ["tiger-left", "tiger-right"]
    assert m.discount == 0.75
    np.testing.assert_array_equal(m.T[0], [[1, 0], [0, 1]])
    np.testing.assert_array_equal(m.T[1], [[0.5, 0.5], [0.5, 0.5]])
    np.testing.assert_array_equal(m.T[2], [[0.5, 0.5], [0.5, 0.5]])
    np.testing.assert_array_equal(m.O[0], [[0.85, 0.15], [0.15, 0.85]])
    np.testing.assert_array_equal(m.O[1], [[0.5, 0.5], [0.5, 0.5]])
    np.testing.assert_array_equal(m.R, [[-1, -1], [-100, 10], [10, -100]])
    np.testing.assert_array_equal(m.start, [0.5, 0.5])


def assert_proper(model) -> None:
    """Rows of T and O and the start belief are distributions (within 1e-5)."""
    for array in (model.T, model.O):
        assert np.all(array >= 0)
        assert np.allclose(array.sum(axis=2), 1.0, atol=1e-5)
    assert np.all(model.start >= 0)
    assert abs(model.start.sum() - 1.0) <= 1e-5
    assert 0.0 <= model.discount <= 1.0


def test_tiger_arrays_equal_the_values_of_the_problem() -> None:
    """Our tiger file: the arrays written out by hand from the problem's definition."""
    m = read_pomdp(problem("tiger"))
    assert_tiger(m)
    assert m.header[0].startswith("The tiger problem (Kaelbling, Littman & Cassandra 1998)")


def test_cost_problems_are_negated() -> None:
    """`values: cost`: `R: 0 : 0 : * : * 4` is a reward of -4."""
    m = parse_pomdp(
        "discount: 0.9\nvalues: cost\nstates: 2\nactions: 2\nobservations: 1\n"
        "T: * identity\nO: * uniform\nR: 0 : 0 : * : * 4\nR: 0 : 1 : * : * -4\n"
        "R: 1 : 1 : * : * -3\n"
    )
    np.testing.assert_array_equal(m.R, [[-4.0, 4.0], [0.0, 3.0]])
    assert m.states == ["s0", "s1"]


def test_rewards_on_end_state_and_observation_are_expected_values() -> None:
    """`R: * : * : goal : seen 1` pays where a move reaches the goal and it is seen there:
    the expected reward weighs it by T and O (worked out by hand)."""
    m = parse_pomdp(
        "discount: 0.9\nvalues: reward\nstates: a b goal\nactions: left right\n"
        "observations: seen unseen\n"
        "T: left\n1 0 0\n1 0 0\n0 1 0\nT: right\n0 1 0\n0 0.5 0.5\n0 0 1\n"
        "O: * : a : unseen 1\nO: * : b : unseen 1\nO: * : goal : seen 0.75\n"
        "O: * : goal : unseen 0.25\nR: * : * : goal : seen 1\n"
    )
    # right from b reaches the goal half the time, seen there 3 times in 4; staying in the
    # goal (right from goal) is seen there too
    np.testing.assert_array_equal(m.R, [[0, 0, 0], [0, 0.5 * 0.75, 0.75]])


def test_index_references_and_glued_colons() -> None:
    """`R: radio : 1 : *: * -4` names a state by its index and glues `*:` together."""
    m = parse_pomdp(
        "discount: 0.9\nvalues: reward\nstates: home away\nactions: stay radio walk\n"
        "observations: 1\nT: * identity\nO: * uniform\nR: stay : * : * : * -10\n"
        "R: radio : 1 : *: * -4\n"
    )
    np.testing.assert_array_equal(m.R, [[-10, -10], [0, -4], [0, 0]])


@pytest.mark.parametrize("path", bad_files(), ids=lambda p: p.stem)
def test_bad_files_are_refused_with_their_place(path: Path) -> None:
    """Each of our bad files is a PomdpSyntaxError naming the file (and, for text, the
    line and column): never another exception, never a model."""
    with pytest.raises(PomdpSyntaxError) as info:
        read_pomdp(path)
    error = info.value
    assert error.file == str(path)
    if b"\0" not in path.read_bytes():  # a NUL byte: refused as not a text file
        assert error.line is not None and error.column is not None
        assert str(error).startswith(f"{path}:{error.line}:{error.column}: ")


def test_a_row_within_the_tolerance_scales_its_reward(solver_binary: Path, tmp_path: Path) -> None:
    """An O row summing to 1.0000001 (within the 1e-5 tolerance) is kept as written, and the
    expected reward R(a, s) = sum_s' T(s, a, s') sum_z O(a, s', z) r scales with it:
    -1.0000001 for a listening cost of 1 in tiger-left. The vendored solver's first epoch
    (one vector per action, its reward row) agrees."""
    tiger = problem("tiger").read_text()
    text = tiger.replace("O: listen\n0.85 0.15", "O: listen\n0.8500001 0.15")
    assert text != tiger
    m = parse_pomdp(text)
    np.testing.assert_array_equal(m.O[0], [[0.8500001, 0.15], [0.15, 0.85]])
    np.testing.assert_allclose(m.R[0], [-1.0000001, -1.0], rtol=0, atol=1e-15)
    path = tmp_path / "near.POMDP"
    path.write_text(text)
    first = PomdpSolve(horizon=1, binary=solver_binary).solve(path).alpha
    for action, vector in zip(first.actions, first.vectors, strict=True):
        np.testing.assert_allclose(vector, m.R[action], rtol=0, atol=1e-12)
    assert sorted(first.actions.tolist()) == list(range(m.n_actions))


def test_start_variants() -> None:
    """start: vector, uniform, a name, include and exclude lists; default uniform."""
    body = "T: * identity\nO: * uniform\n"
    cases = {
        "": [0.5, 0.5],
        "start: 0.25 0.75": [0.25, 0.75],
        "start: uniform": [0.5, 0.5],
        "start: tiger-right": [0.0, 1.0],
        "start include: tiger-left": [1.0, 0.0],
        "start exclude: 0": [0.0, 1.0],
    }
    for line, expected in cases.items():
        m = parse_pomdp(TIGER_TEXT + line + "\n" + body)
        np.testing.assert_array_equal(m.start, expected)


def test_entry_forms_wildcards_and_overrides() -> None:
    """Single entries, rows, matrices, uniform/identity, `*`, later lines win."""
    text = (
        TIGER_TEXT
        + """start: 0.3 0.7
T: * : * : tiger-left 1.0
T: listen : tiger-right 0.25 0.75
T: open-left uniform
T: open-right : 1 0.3 0.7
T: open-right : 0 : 0 0.5
T: open-right : 0 : 1 0.5
O: listen
0.85 0.15
0.15 0.85
O: * : * : tiger-left 0.5
O: open-left : * : tiger-right 0.5
O: open-right : tiger-left uniform
O: open-right : tiger-right 0.5 0.5
O: listen : * : tiger-right 0.5
R: * : * : * : * -1
R: listen : tiger-left : tiger-left 2 4
R: open-left : tiger-right
1 1
3 3
"""
    )
    m = parse_pomdp(text)
    np.testing.assert_array_equal(m.T[0], [[1, 0], [0.25, 0.75]])
    np.testing.assert_array_equal(m.T[1], [[0.5, 0.5], [0.5, 0.5]])
    np.testing.assert_array_equal(m.T[2], [[0.5, 0.5], [0.3, 0.7]])
    np.testing.assert_array_equal(m.O[0], [[0.5, 0.5], [0.5, 0.5]])
    # listen in tiger-left stays in tiger-left and hears each side half the time: 2, 4
    np.testing.assert_allclose(m.R[0], [3.0, -1.0])
    # open-left in tiger-right: half to each state, rewards 1 and 3 there
    np.testing.assert_allclose(m.R[1], [-1.0, 2.0])
    np.testing.assert_array_equal(m.R[2], [-1.0, -1.0])


def test_separated_signs_and_exponents() -> None:
    """The original reads `- 1` as a signed number and 5.5 reads exponents."""
    m = parse_pomdp(TIGER_TEXT + "T: * identity O: * uniform R: listen : * : * : * - 1.5e1")
    np.testing.assert_array_equal(m.R[0], [-15.0, -15.0])


@pytest.mark.parametrize(
    ("text", "line", "column", "words"),
    [
        (
            "discount: 0.5\nvalues: reward\nstates: a b\nactions: x\nobservations: o\n"
            "T: x : a : c 1.0\n",
            6,
            12,
            "no state with name 'c'",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x : a : 0 1.0\n",
            6,
            8,
            "given as a count",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x : 0 : 2 1.0\n",
            6,
            12,
            "out of range",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x\n1 0\n0 1 0\n",
            8,
            5,
            "too many numbers",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x\n1 0 0\nO: x uniform\n",
            8,
            1,
            "too few numbers",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x : 0 : 0 1.5\n",
            6,
            14,
            "between 0 and 1",
        ),
        ("discount: 0.5\nvalues: reward\nstates: a a\n", 3, 11, "appears twice"),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x identity\nO: x identity\n",
            7,
            6,
            "expected",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "start: 0.5 0.6\nT: x identity\nO: x uniform\n",
            6,
            8,
            "sums to 1.1",
        ),
        (
            "discount: 0.5\nvalues: reward\nstates: 2\nactions: x\nobservations: o\n"
            "T: x identity\ndiscount: 0.9\n",
            7,
            1,
            "must come before",
        ),
        (
            "discount: 0.5 values: reward states: 2 actions: x observations: o ;",
            1,
            67,
            "illegal character",
        ),
    ],
)
def test_errors_are_located(text: str, line: int, column: int, words: str) -> None:
    """Each mistake is reported at its line and column with a message that says what."""
    with pytest.raises(PomdpSyntaxError) as info:
        parse_pomdp(text, source="x.POMDP")
    assert (info.value.file, info.value.line, info.value.column) == ("x.POMDP", line, column)
    assert words in info.value.message


def test_missing_file_is_a_user_error(tmp_path: Path) -> None:
    """A missing file is a PomdpSyntaxError naming it, not an OSError traceback."""
    with pytest.raises(PomdpSyntaxError, match="cannot read"):
        read_pomdp(tmp_path / "nope.POMDP")


# ---- the original's files (the optional reference suite) ----------------------------


@pytest.mark.reference
def test_reference_corpus_is_there() -> None:
    """The reference tests have the corpus's files to run on."""
    assert len(PROBLEMS) >= 18 and len(MALFORMED) >= 14


@pytest.mark.reference
@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_reads_every_reference_problem_like_the_original(path: Path, reference_dir: Path) -> None:
    """Problems the original solved read as proper distributions; those it refused
    (ejs4-7 say `values: rewards`) are refused at the line the original names."""
    rejected, lines = original_rejected(original_outputs(reference_dir, path.stem))
    if not rejected:
        model = read_pomdp(path)
        assert_proper(model)
        assert model.T.shape[0] == model.n_actions and model.R.shape == (
            model.n_actions,
            model.n_states,
        )
        return
    with pytest.raises(PomdpSyntaxError) as info:
        read_pomdp(path)
    assert info.value.file == str(path)
    assert info.value.line in lines and info.value.column is not None


@pytest.mark.reference
def test_the_originals_tiger_arrays_by_hand(reference_dir: Path) -> None:
    """tiger.aaai: the arrays written out by hand from the problem's definition."""
    m = read_pomdp(reference_dir / "problems" / "tiger.aaai.POMDP")
    assert_tiger(m)
    assert m.header[0].startswith("This is the tiger problem")


@pytest.mark.reference
def test_the_originals_cost_problem_is_negated(reference_dir: Path) -> None:
    """ejs3 says `values: cost`: R : 0 : 0 ... 4 is a reward of -4."""
    m = read_pomdp(reference_dir / "problems" / "ejs3.POMDP")
    np.testing.assert_array_equal(m.R, [[-4.0, 4.0], [0.0, 3.0]])
    assert m.states == ["s0", "s1"]


@pytest.mark.reference
def test_the_originals_end_state_rewards_are_expected_values(reference_dir: Path) -> None:
    """1d: `R: * : * : goal : goal 1` pays where a move reaches the goal (worked by hand)."""
    m = read_pomdp(reference_dir / "problems" / "1d.POMDP")
    np.testing.assert_array_equal(m.R, [[0, 0, 1, 0], [0, 1, 0, 0]])


@pytest.mark.reference
def test_the_originals_index_references_and_glued_colons(reference_dir: Path) -> None:
    """concert: `R: radio : 1 : *: * -4` uses a state index and `*:` without a space."""
    m = read_pomdp(reference_dir / "problems" / "concert.POMDP")
    np.testing.assert_array_equal(m.R, [[-10, -10], [0, -4], [0, 0]])


@pytest.mark.reference
@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.stem)
def test_malformed_files_get_the_originals_verdict(path: Path, reference_dir: Path) -> None:
    """Accepted where the original solved it; otherwise rejected, located, same line."""
    rejected, lines = malformed_verdict(reference_dir, path.stem)
    if not rejected:
        model = read_pomdp(path)
        assert_proper(model)
        return
    with pytest.raises(PomdpSyntaxError) as info:
        read_pomdp(path)
    error = info.value
    assert error.file == str(path) and error.line is not None and error.column is not None
    assert str(error).startswith(f"{path}:{error.line}:{error.column}: ")
    if lines:
        assert error.line in lines


@pytest.mark.reference
@pytest.mark.parametrize("stem", ["sci_notation_ok", "prob_sum_within_1e-5"])
def test_immediate_rewards_match_the_originals_first_epoch(stem: str, reference_dir: Path) -> None:
    """After one epoch the original's vectors are R[a, :]: ours must be the same, including
    -1.0000001 where a row that sums to 1.0000001 scales the listening cost."""
    model = read_pomdp(reference_dir / "malformed" / f"{stem}.POMDP")
    alpha = read_alpha(reference_dir / "malformed" / f"{stem}.alpha")
    for action, vector in zip(alpha.actions, alpha.vectors, strict=True):
        np.testing.assert_allclose(model.R[action], vector, rtol=0, atol=1e-12)
    assert sorted(alpha.actions.tolist()) == list(range(model.n_actions))
