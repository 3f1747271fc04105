"""The package's `.POMDP` reader and the solver's parser read one language: on the
spellings where they once parted, on every file of the project's corpus and on seeded
random files, both refuse, or both accept with the same sizes, discount, T, O, R and
start (`pomdp-solve -parse_only full`, the sanitizer build). And both refuse a model over
the one size limit they share before allocating it."""

from __future__ import annotations

import random
import subprocess
import time
import tracemalloc
from pathlib import Path

import pytest
from helpers import bad_files, load_script, problem, problem_files

from atepomdp.errors import PomdpSyntaxError
from atepomdp.formats.pomdp_read import MAX_COUNT, MAX_ENTRIES, read_pomdp, table_entries

fuzz = load_script("fuzz_cli")

PREAMBLE = "discount: 0.9\nvalues: reward\nstates: 2\nactions: 2\nobservations: 2\n"
BODY = "T: * identity\nO: * uniform\n"

#: spellings the readers once read differently (the first column: what the solver does)
SPELLINGS = {
    "reset_row": (False, PREAMBLE + BODY + "T: 0 : 0 reset\n"),
    "reset_matrix": (False, PREAMBLE + BODY + "T: 0 reset\n"),
    "count_glued_to_keyword": (
        False,
        "discount: 0.9\nvalues: reward\nstates: 2\nactions: 3observations: 3\n" + BODY,
    ),
    "number_glued_to_name": (False, PREAMBLE + BODY + "R: * : * : * : * 1left\n"),
    "number_with_two_points": (False, PREAMBLE + BODY + "R: * : * : * : * 1.2.3\n"),
    "plus_discount": (True, PREAMBLE.replace("discount: 0.9", "discount:+0.95") + BODY),
    "minus_discount_apart": (False, PREAMBLE.replace("0.9", "- 0.5") + BODY),
    "signed_probability": (True, PREAMBLE + BODY + "T: 0 : 0 : 0 +1\nT: 0 : 0 : 1 -0\n"),
    "sign_apart_from_reward": (True, PREAMBLE + BODY + "R: * : * : * : * -\n  3\n"),
    "sign_then_comment": (False, PREAMBLE + BODY + "R: * : * : * : * - # c\n3\n"),
    "reward_overflow": (False, PREAMBLE + BODY + "R: * : * : * : * 1e999\n"),
    "reward_underflow": (True, PREAMBLE + BODY + "R: * : * : * : * 1e-400\n"),
    "probability_subnormal": (
        True,
        PREAMBLE + "T: * identity\nO: * : * : 0 1e-310\nO: * : * : 1 1\n",
    ),
    "number_too_long": (False, PREAMBLE + BODY + "R: * : * : * : * " + "1" * 130 + "\n"),
    "count_of_ten_digits": (False, PREAMBLE.replace("states: 2", "states: 0000000002") + BODY),
    "index_of_ten_digits": (False, PREAMBLE + BODY + "R: 0000000000 : * : * : * 1\n"),
    "count_over_the_limit": (False, PREAMBLE.replace("states: 2", "states: 1000001") + BODY),
    "latin1_in_a_comment": (True, PREAMBLE + "# caf\udce9\n" + BODY),
    "latin1_in_a_name": (False, PREAMBLE.replace("states: 2", "states: caf\udce9 b") + BODY),
    "split_rewards_override": (
        True,
        PREAMBLE
        + "T: * uniform\nO: * uniform\nR: * : * : * : * 1\nR: 0 : * : 1 : 0 5\n"
        + "R: 1 : 1 : * : 1 -2\nR: 1 : 1 : * : * 3\nR: * : 0\n1 2\n3 4\n",
    ),
}


def _write(path: Path, text: str) -> Path:
    """Write a test file's text (lone surrogates become the bytes they stand for)."""
    path.write_bytes(text.encode("utf-8", errors="surrogateescape"))
    return path


@pytest.mark.parametrize("name", sorted(SPELLINGS))
def test_spellings(name: str, solver_binary_asan: Path, tmp_path: Path) -> None:
    """Each spelling: the verdict the solver's parser gives (written in the table), and the
    package's reader agrees with it, arrays and all."""
    accepted, text = SPELLINGS[name]
    path = _write(tmp_path / f"{name}.POMDP", text)
    solver = fuzz.parse_with_solver(solver_binary_asan, path, "true")
    assert solver.returncode == (0 if accepted else 255), solver.stderr
    verdict, problem_found = fuzz.compare_readers(solver_binary_asan, path)
    assert problem_found == ""
    assert verdict == ("accepted" if accepted else "refused")


@pytest.mark.parametrize(
    "path", problem_files() + bad_files(), ids=lambda p: f"{p.parent.name}/{p.name}"
)
def test_corpus(path: Path, solver_binary_asan: Path) -> None:
    """Every problem and malformed file of the project: the same verdict, the same model."""
    verdict, problem_found = fuzz.compare_readers(solver_binary_asan, path)
    assert problem_found == ""
    assert verdict == ("refused" if path.parent.name == "bad_pomdp" else "accepted")


def test_random_files(solver_binary: Path, tmp_path: Path) -> None:
    """300 seeded random models, respelled models and mutated corpus files: no
    disagreement, and each verdict is common enough to mean something."""
    corpus = fuzz.base_corpus(tmp_path, solver_binary)
    verdicts = []
    for path in fuzz.mutations(corpus, 300, seed=12, work=tmp_path):
        if path.suffix != ".POMDP":
            continue
        verdict, problem_found = fuzz.compare_readers(solver_binary, path)
        assert problem_found == "", path.read_bytes()[:2000]
        verdicts.append(verdict)
    assert verdicts.count("accepted") >= 100 and verdicts.count("refused") >= 50


def test_mutations_are_seeded(tmp_path: Path, solver_binary: Path) -> None:
    """The same seed gives the same inputs, another seed others."""
    (tmp_path / "c").mkdir()
    corpus = fuzz.base_corpus(tmp_path / "c", solver_binary)
    runs = []
    for seed, folder in ((5, "a"), (5, "b"), (6, "c2")):
        (tmp_path / folder).mkdir()
        made = fuzz.mutations(corpus, 40, seed=seed, work=tmp_path / folder)
        runs.append([p.read_bytes() for p in made])
    assert runs[0] == runs[1] != runs[2]


def test_the_shared_size_limit(solver_binary: Path, tmp_path: Path) -> None:
    """8191 states, 1 action, 1 observation need 2^26 - 1 entries: the solver reads such a
    model and the package's limit admits it; 8192 states need more: both refuse, the
    package's reader before allocating anything."""
    assert table_entries(8191, 1, 1) == MAX_ENTRIES - 1 < table_entries(8192, 1, 1)
    for states, expect in ((8191, 0), (8192, 255)):
        path = tmp_path / f"s{states}.POMDP"
        path.write_text(
            f"discount: 0.9\nvalues: reward\nstates: {states}\nactions: 1\nobservations: 1\n"
            "T: 0 identity\nO: 0 uniform\n"
        )
        done = subprocess.run(
            [str(solver_binary), "-pomdp", str(path), "-parse_only", "true"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == expect, done.stderr
    with pytest.raises(PomdpSyntaxError, match="model too large"):
        read_pomdp(tmp_path / "s8192.POMDP")
    path = tmp_path / "count.POMDP"
    path.write_text(PREAMBLE.replace("states: 2", f"states: {MAX_COUNT + 1}") + BODY)
    with pytest.raises(PomdpSyntaxError, match=f"1 to {MAX_COUNT}"):
        read_pomdp(path)


@pytest.mark.parametrize("states", [30000, 100000000])
def test_a_small_file_claiming_a_huge_model(states: int, tmp_path: Path) -> None:
    """A 200-byte file claiming 30000 (or 10^8) states is refused at once, with its place,
    allocating almost nothing (it once took 17.6 GB and 85 s, or a MemoryError)."""
    path = tmp_path / "huge.POMDP"
    path.write_text(
        f"discount: 0.9\nvalues: reward\nstates: {states}\nactions: 2\nobservations: 2\n"
        "T: * uniform\nO: * uniform\nR: * : * : * : * 1\n"
    )
    tracemalloc.start()
    began = time.perf_counter()
    try:
        with pytest.raises(PomdpSyntaxError) as refused:
            read_pomdp(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - began < 1.0
    assert peak < 5_000_000
    where = (refused.value.line, refused.value.column)
    assert where == ((6, 1) if states == 30000 else (3, 9)), refused.value


def test_random_models_read_the_same_in_every_spelling(solver_binary: Path, tmp_path: Path) -> None:
    """A model respelled (signs, exponents, comments, line breaks) is the same model."""
    rng = random.Random(3)
    for k in range(40):
        text = fuzz.random_model(rng)
        plain = _write(tmp_path / f"plain{k}.POMDP", text)
        other = _write(tmp_path / f"other{k}.POMDP", fuzz.respell(text.encode(), rng).decode())
        a, b = read_pomdp(plain), read_pomdp(other)
        for name in ("T", "O", "R", "start"):
            assert (getattr(a, name) == getattr(b, name)).all(), (name, other.read_text())
        assert a.discount == b.discount


def test_tiger_is_still_tiger() -> None:
    """The reader still reads the project's tiger exactly (nothing lost on the way)."""
    m = read_pomdp(problem("tiger"))
    assert m.R.tolist() == [[-1, -1], [-100, 10], [10, -100]]
