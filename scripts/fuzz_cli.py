"""Hostile inputs against the command line and both `.POMDP` readers, under the sanitizer build.

    .venv/bin/python scripts/fuzz_cli.py [--seed 0] [--mutations 400] [--keep DIR]

The corpus is the project's own: its malformed files (tests/data/bad_pomdp), its problems
(tests/data/problems), the shipped layouts, a solution's `.alpha` / `.pg`, a few hostile
files written here (binary junk, huge indices, a byte-order mark), and ``--mutations``
seeded mutations of all of them (tokens deleted, doubled, swapped, glued together or
replaced by hostile ones; bytes flipped; the text cut short). Every input goes

- to both readers: the package's (`read_pomdp`) and the solver's (`pomdp-solve
  -parse_only`, the AddressSanitizer + UBSan build). They must agree: both refuse it, or
  both accept it with the same sizes, discount, T, O, R and start belief (compared
  entry by entry for models of up to `FULL_ENTRIES` entries);
- to the command line, in this process: `atepomdp inspect` (every kind), `atepomdp show
  --grid-only` (layouts), `atepomdp solve --horizon 2` with the sanitizer build (small
  models both readers accept). Each must end with exit 0, 1 or 2, never a traceback.

It prints one line per problem found and a summary; the exit status is 1 when there was
any traceback, sanitizer report or disagreement (0 and 0 and 0 is the bar). The same
seed gives the same inputs. ``--keep DIR`` copies every input that found a problem there.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import random
import re
import shutil
import subprocess
import sys
import tempfile
import traceback
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
ASAN = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve-asan"
FULL_ENTRIES = 20_000  # compare arrays entry by entry up to this many T + O entries
SOLVE_STATES = 12  # solve accepted models up to this many states
SANITIZER = re.compile(r"Sanitizer|runtime error:")

# what a mutation may put in place of a token: the grammar's words and marks, and numbers
# and names at the edges of what the readers accept
HOSTILE_TOKENS = (
    "discount", "values", "states", "actions", "observations", "start", "include",
    "exclude", "reset", "uniform", "identity", "reward", "cost", "T", "O", "R", ":", "*",
    "0", "1", "2", "-0", "+1", "- 1", "-1", "+0.5", "1.", "1e999", "-1e999", "1e-310",
    "1e5x", ".5", "1.2.3", "0000000001", "0000000000", "100000000", "30000", "1000001",
    "3observations", "a-b", "x_1", "\ufeff", "\x00", "\xe9", "#", "\n", "-", "+",
    "1" * 130, "9" * 12,
)  # fmt: skip
_TOKEN = re.compile(r"\s+|#[^\n]*|[^\s:*#]+|[:*]")


@dataclass
class Findings:
    """What the run found, counted, and the inputs behind each problem."""

    inputs: Counter[str] = field(default_factory=Counter)
    readers: Counter[str] = field(default_factory=Counter)
    exits: Counter[int] = field(default_factory=Counter)
    tracebacks: list[str] = field(default_factory=list)
    sanitizer: list[str] = field(default_factory=list)
    disagreements: list[str] = field(default_factory=list)
    culprits: list[Path] = field(default_factory=list)

    @property
    def problems(self) -> int:
        """Tracebacks, sanitizer reports and disagreements together."""
        return len(self.tracebacks) + len(self.sanitizer) + len(self.disagreements)


# ---- the corpus -------------------------------------------------------------------------


def base_corpus(work: Path, binary: Path) -> list[Path]:
    """The project's own files and the hostile ones written here (into ``work``)."""
    files = sorted((DATA / "bad_pomdp").glob("*.POMDP")) + sorted(
        (DATA / "problems").glob("*.POMDP")
    )
    layouts = REPO / "atepomdp" / "layouts" / "data"
    for layout in sorted(layouts.glob("*.txt")):
        files.append(_copy(layout, work / f"layout-{layout.name}"))
    tiger = DATA / "problems" / "tiger.POMDP"
    subprocess.run(
        [str(binary), "-pomdp", str(tiger), "-o", str(work / "tiger"), "-horizon", "3"],
        capture_output=True,
        check=True,
        timeout=120,
    )
    files += [work / "tiger.alpha", work / "tiger.pg"]
    hostile = {
        "junk.alpha": b"\x00\x01\x02garbage\xff\xfe\n",
        "junk.pg": b"\x00\x01\x02garbage\xff\xfe\n",
        "huge-action.alpha": b"100000000000000000000\n1.0 2.0\n\n",
        "negative-action.alpha": b"-1\n1.0 2.0\n\n",
        "infinite-value.alpha": b"0\ninf 1.0\n\n",
        "huge-node.pg": b"0 0 100000000000000000000 1\n",
        "negative-action.pg": b"0 -1 0 1\n",
        "claims-30000-states.POMDP": (
            b"discount: 0.9\nvalues: reward\nstates: 30000\nactions: 2\nobservations: 2\n"
            b"T: * uniform\nO: * uniform\nR: * : * : * : * 1\n"
        ),
        "claims-1e8-states.POMDP": (
            b"discount: 0.9\nvalues: reward\nstates: 100000000\nactions: 1\nobservations: 1\n"
        ),
        "bom.POMDP": b"\xef\xbb\xbf" + tiger.read_bytes(),
        "layout-bom.txt": b"\xef\xbb\xbf" + (layouts / "sample.txt").read_bytes(),
        "layout-one-object.txt": b"name: one\n..A\n.H.\n",
        "layout-escape.txt": b"name: ../../x\nA.B\n.H.\n",
    }
    for name, data in hostile.items():
        (work / name).write_bytes(data)
        files.append(work / name)
    return files


def _copy(source: Path, target: Path) -> Path:
    """Copy a file; the copy's path."""
    shutil.copyfile(source, target)
    return target


def mutate(data: bytes, rng: random.Random) -> bytes:
    """One to three seeded mutations of a file's bytes."""
    text = data.decode("utf-8", errors="surrogateescape")
    for _ in range(rng.randint(1, 3)):
        pieces = _TOKEN.findall(text) or [text]
        words = [i for i, p in enumerate(pieces) if p.strip()]
        op = rng.choice(("delete", "double", "swap", "glue", "replace", "replace", "cut", "byte"))
        if op == "byte" or not words:
            raw = bytearray(text.encode("utf-8", errors="surrogateescape"))
            if raw:
                raw[rng.randrange(len(raw))] = rng.randrange(256)
            text = raw.decode("utf-8", errors="surrogateescape")
            continue
        i = rng.choice(words)
        if op == "delete":
            pieces[i] = ""
        elif op == "double":
            pieces[i] = pieces[i] + " " + pieces[i]
        elif op == "swap":
            j = rng.choice(words)
            pieces[i], pieces[j] = pieces[j], pieces[i]
        elif op == "glue":  # remove the white space after a token
            if i + 1 < len(pieces) and not pieces[i + 1].strip():
                pieces[i + 1] = ""
        elif op == "replace":
            pieces[i] = rng.choice(HOSTILE_TOKENS)
        elif op == "cut":
            pieces = pieces[: i + 1]
        text = "".join(pieces)
    return text.encode("utf-8", errors="surrogateescape")


def respell(data: bytes, rng: random.Random) -> bytes:
    """The same model written differently, as the grammar allows: a number with a sign,
    an exponent or trailing zeros, a comment or a line break between tokens, white
    space around a ':' taken away."""
    pieces = _TOKEN.findall(data.decode("utf-8", errors="surrogateescape"))
    for _ in range(rng.randint(1, 4)):
        i = rng.randrange(len(pieces))
        piece = pieces[i]
        if re.fullmatch(r"[0-9]+\.[0-9]*([eE][+-]?[0-9]+)?", piece):  # not an index
            value = float(piece)
            pieces[i] = rng.choice(
                [f"+{piece}", f"+ {piece}", f"{value!r}", f"{value:e}", f"{piece}0"
                 if "." in piece else f"{piece}.", f"{value * 10:g}e-1"]
            )  # fmt: skip
        elif not piece.strip() and 0 < i < len(pieces) - 1 and pieces[i - 1] not in "+-":
            pieces[i] = (
                rng.choice(["", " # a comment\n", "\n", "\t"])
                if (pieces[i - 1] == ":" or pieces[i + 1] == ":")
                else rng.choice([" # a comment\n", "\n", "\t", "\r\n"])
            )
    return "".join(pieces).encode("utf-8", errors="surrogateescape")


def random_model(rng: random.Random) -> str:
    """A small random model in the grammar's many forms: names or counts, rows,
    matrices, single entries, wildcards, start forms, rewards of every shape."""
    n_s, n_a, n_z = rng.randint(1, 4), rng.randint(1, 3), rng.randint(1, 3)
    named = rng.random() < 0.5
    states = [f"s{k}" for k in range(n_s)] if named else [str(k) for k in range(n_s)]
    lines = [
        f"discount: {rng.choice(['0.95', '1', '0', '0.5'])}",
        f"values: {rng.choice(['reward', 'cost'])}",
        f"states: {' '.join(states) if named else n_s}",
        f"actions: {n_a}",
        f"observations: {n_z}",
    ]
    rng.shuffle(lines)
    start = rng.choice(["", "start: uniform", f"start: {' '.join(['0'] * (n_s - 1) + ['1'])}"])
    if named and rng.random() < 0.3:
        start = f"start: {states[-1]}"
    if rng.random() < 0.2:
        start = f"start include: {states[0]}"
    lines.append(start)

    def row(width: int) -> str:
        weights = [rng.choice([0, 1, 2, 3]) for _ in range(width)]
        if not any(weights):
            weights[rng.randrange(width)] = 1
        return " ".join(repr(w / sum(weights)) for w in weights)

    for a in range(n_a):
        form = rng.choice(["matrix", "rows", "identity", "uniform", "entries"])
        if form == "matrix":
            lines.append(f"T: {a}\n" + "\n".join(row(n_s) for _ in range(n_s)))
        elif form == "rows":
            lines += [f"T: {a} : {states[s]} {row(n_s)}" for s in range(n_s)]
        elif form in ("identity", "uniform"):
            lines.append(f"T: {a} {form}")
        else:
            lines.append(f"T: {a} : * : {states[0]} 1")
        form = rng.choice(["matrix", "rows", "uniform", "star"])
        if form == "matrix":
            lines.append(f"O: {a}\n" + "\n".join(row(n_z) for _ in range(n_s)))
        elif form == "rows":
            lines += [f"O: {a} : {states[s]} {row(n_z)}" for s in range(n_s)]
        else:
            lines.append(f"O: {'*' if form == 'star' else a} uniform")
    for _ in range(rng.randint(0, 5)):
        a, s = rng.choice(["*", *map(str, range(n_a))]), rng.choice(["*", *states])
        v = lambda: rng.choice(["1", "-2.5", "+3", "- 4", "0", "1e3", "7.25"])  # noqa: E731
        form = rng.choice(["cell", "entry", "row", "matrix"])
        if form == "cell":
            lines.append(f"R: {a} : {s} : * : * {v()}")
        elif form == "entry":
            lines.append(f"R: {a} : {s} : {rng.choice(['*', *states])} : * {v()}")
        elif form == "row":
            lines.append(f"R: {a} : {s} : {rng.choice(states)} {' '.join(v() for _ in range(n_z))}")
        else:
            lines.append(f"R: {a} : {s}\n" + " ".join(v() for _ in range(n_s * n_z)))
    return "\n".join(lines) + "\n"


def mutations(corpus: list[Path], count: int, seed: int, work: Path) -> list[Path]:
    """``count`` seeded inputs (the same for the same seed): a third random models, a
    third respelled models (both mostly valid: the readers must read them alike), a
    third mutated corpus files (mostly broken: both must refuse them)."""
    rng = random.Random(seed)
    models = [p for p in corpus if p.suffix == ".POMDP" and "bad_pomdp" not in p.parts]
    made = []
    for k in range(count):
        kind = k % 3
        if kind == 0:
            target = work / f"m{k:05d}-random.POMDP"
            text = random_model(rng).encode()
            target.write_bytes(mutate(text, rng) if rng.random() < 0.3 else text)
        elif kind == 1:
            source = rng.choice(models)
            target = work / f"m{k:05d}-respelled-{source.name}"
            target.write_bytes(respell(source.read_bytes(), rng))
        else:
            source = rng.choice(corpus)
            target = work / f"m{k:05d}-{source.name}"
            target.write_bytes(mutate(source.read_bytes(), rng))
        made.append(target)
    return made


# ---- the two readers ----------------------------------------------------------------------


def parse_with_solver(binary: Path, path: Path, mode: str) -> subprocess.CompletedProcess[str]:
    """`pomdp-solve -pomdp PATH -parse_only MODE`."""
    return subprocess.run(
        [str(binary), "-pomdp", str(path), "-parse_only", mode],
        capture_output=True,
        text=True,
        errors="replace",
        timeout=300,
        check=False,
    )


def solver_arrays(stdout: str) -> dict[str, object]:
    """Sizes, discount, start and the T / O / R entries of `-parse_only full`'s output."""
    out: dict[str, object] = {"T": {}, "O": {}, "R": {}}
    for line in stdout.splitlines():
        head, _, rest = line.partition(": ")
        if head in ("T", "O", "R"):
            *index, value = rest.replace(" : ", " ").split()
            out[head][tuple(int(i) for i in index)] = float(value)  # type: ignore[index]
        elif head in ("states", "actions", "observations"):
            out[head] = int(rest)
        elif head == "discount":
            out[head] = float(rest)
        elif head == "start" and rest not in ("given", "uniform"):
            out["start_vector"] = [float(v) for v in rest.split()]
    return out


def compare_readers(binary: Path, path: Path) -> tuple[str, str]:
    """Both readers on one file: (verdict, problem). Verdict is "refused", "accepted" or
    "crashed"; problem is "" when they agree and neither crashed, else what went wrong."""
    from atepomdp.errors import PomdpSyntaxError
    from atepomdp.formats.pomdp_read import read_pomdp, table_entries

    sizes = parse_with_solver(binary, path, "true")
    if SANITIZER.search(sizes.stderr) or sizes.returncode not in (0, 255):
        return "crashed", f"the solver's parser exit {sizes.returncode}: {sizes.stderr[-800:]}"
    try:
        model = read_pomdp(path)
    except PomdpSyntaxError as exc:
        if sizes.returncode == 0:
            return "crashed", f"the Python reader refuses what the solver reads: {exc}"
        return "refused", ""
    except Exception:  # a traceback: the reader crashed
        return "crashed", "the Python reader raised:\n" + traceback.format_exc()
    if sizes.returncode != 0:
        first = sizes.stderr.strip().splitlines()[:1]
        return "crashed", f"the solver refuses what the Python reader reads: {first}"
    said = solver_arrays(sizes.stdout)
    shape = (model.n_states, model.n_actions, model.n_observations)
    if (said["states"], said["actions"], said["observations"]) != shape:
        return "crashed", f"sizes differ: solver {said}, Python {shape}"
    if abs(float(said["discount"]) - model.discount) > 1e-14:  # type: ignore[arg-type]
        return "crashed", f"discounts differ: {said['discount']} and {model.discount}"
    if table_entries(*(shape[0], shape[1], shape[2])) > FULL_ENTRIES:
        return "accepted", ""
    full = solver_arrays(parse_with_solver(binary, path, "full").stdout)
    for name, array in (("T", model.T), ("O", model.O), ("R", model.R)):
        got = np.zeros(array.shape)
        entries: dict[tuple[int, ...], float] = full[name]  # type: ignore[assignment]
        if len(entries) != array.size:
            return "crashed", f"{name}: the solver printed {len(entries)} of {array.size} entries"
        for key, value in entries.items():
            got[key] = value
        exact = name != "R"  # rewards are sums, in another order
        if not np.allclose(got, array, rtol=0 if exact else 1e-12, atol=0 if exact else 1e-12):
            return "crashed", f"{name} differs between the readers"
    if not np.array_equal(np.array(full["start_vector"]), model.start):
        return "crashed", "the start beliefs differ"
    return "accepted", ""


# ---- the command line -------------------------------------------------------------------


def run_cli(argv: list[str]) -> tuple[int, str]:
    """`atepomdp ARGV` in this process: its exit status and stderr, or -1 and the
    traceback when an exception escaped."""
    from atepomdp.cli import main

    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as done:
            code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
            return code, err.getvalue()
        except BaseException:
            return -1, traceback.format_exc()
    return 0, err.getvalue()


def cli_runs(path: Path, accepted: bool, work: Path) -> Iterator[list[str]]:
    """The commands one input goes through."""
    name = path.name
    if name.endswith(".txt"):
        yield ["show", str(path), "--grid-only"]
        return
    yield ["inspect", str(path)]
    if name.endswith((".alpha", ".pg")):
        yield ["inspect", str(path), "--pomdp", str(DATA / "problems" / "tiger.POMDP")]
    if accepted and name.endswith(".POMDP"):
        from atepomdp.formats.pomdp_read import read_pomdp

        if read_pomdp(path).n_states <= SOLVE_STATES:
            out = work / "solved" / path.stem
            out.parent.mkdir(exist_ok=True)
            yield [
                "solve", str(path), "--horizon", "2", "--pomdp-solve", str(ASAN),
                "--out", str(out),
            ]  # fmt: skip


def check(path: Path, binary: Path, work: Path, found: Findings) -> None:
    """Every check of one input; what it found goes into ``found``."""
    problem_seen = False
    accepted = False
    if path.name.endswith(".POMDP"):
        verdict, problem = compare_readers(binary, path)
        found.readers[verdict] += 1
        accepted = verdict == "accepted"
        if problem:
            target = found.sanitizer if SANITIZER.search(problem) else found.disagreements
            target.append(f"{path.name}: {problem}")
            problem_seen = True
    for argv in cli_runs(path, accepted, work):
        code, err = run_cli(argv)
        found.exits[code] += 1
        if code == -1 or "Traceback" in err:
            found.tracebacks.append(f"{path.name}: atepomdp {' '.join(argv[:1])}: {err[-1500:]}")
            problem_seen = True
        elif code not in (0, 1, 2):
            found.tracebacks.append(f"{path.name}: atepomdp {argv[0]} exited {code}: {err[-500:]}")
            problem_seen = True
        if SANITIZER.search(err):
            found.sanitizer.append(f"{path.name}: atepomdp {argv[0]}: {err[-1500:]}")
            problem_seen = True
    if problem_seen:
        found.culprits.append(path)


def fuzz(
    seed: int, count: int, binary: Path = ASAN, keep: Path | None = None, quiet: bool = False
) -> Findings:
    """Run the whole corpus and ``count`` mutations; the findings (the inputs behind any
    problem copied into ``keep``)."""
    found = Findings()
    with tempfile.TemporaryDirectory(prefix="atepomdp-fuzz-") as folder:
        work = Path(folder)
        corpus = base_corpus(work, binary)
        found.inputs["corpus"] = len(corpus)
        mutated = mutations(corpus, count, seed, work)
        found.inputs["mutations"] = len(mutated)
        for path in corpus + mutated:
            before = found.problems
            check(path, binary, work, found)
            if not quiet and found.problems > before:
                print(f"problem: {path.name}", file=sys.stderr)
        if keep is not None and found.culprits:  # copied out before the folder goes
            keep.mkdir(parents=True, exist_ok=True)
            found.culprits = [_copy(p, keep / p.name) for p in found.culprits if p.exists()]
    return found


def summary(found: Findings, seed: int) -> str:
    """The run in a few lines."""
    exits = ", ".join(f"{code}: {n}" for code, n in sorted(found.exits.items()))
    readers = ", ".join(f"{n} {verdict}" for verdict, n in sorted(found.readers.items()))
    return "\n".join(
        [
            f"inputs: {found.inputs['corpus']} corpus files and {found.inputs['mutations']} "
            f"mutations (seed {seed})",
            f"readers: {readers}; {len(found.disagreements)} disagreements",
            f"command line: {sum(found.exits.values())} runs, exit {exits}; "
            f"{len(found.tracebacks)} tracebacks",
            f"sanitizer reports: {len(found.sanitizer)}",
        ]
    )


def main() -> int:
    """The command: run, print problems and the summary; 1 when anything was found."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--mutations", type=int, default=400)
    parser.add_argument("--binary", type=Path, default=ASAN, help="pomdp-solve to parse with")
    parser.add_argument("--keep", type=Path, default=None, help="copy problem inputs here")
    args = parser.parse_args()
    found = fuzz(args.seed, args.mutations, args.binary, args.keep)
    for line in found.tracebacks + found.sanitizer + found.disagreements:
        print(line)
    print(summary(found, args.seed))
    return 1 if found.problems else 0


if __name__ == "__main__":
    sys.exit(main())
