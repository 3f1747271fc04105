"""Benchmark the vendored pomdp-solve on the classic problems and ate4x5 to convergence.

Prints one row per run: problem, method, horizon, vectors, wall seconds, user CPU seconds
and user + system CPU seconds (medians of --repeat runs; on a shared machine compare user
CPU), and the original pomdp-solve 5.5.2's wall time as shared/reference/TIMINGS.md
records it. `--ate DIR` adds every .POMDP in DIR (e.g. built by `atepomdp build LAYOUT
--variant D --out DIR`), solved by incprune to the horizon its header states, with
`-time_limit --time-limit` (a row marked "time limit" did not finish). `--methods` prints
instead every method against incprune on the project's problems (tests/data/problems) and
the Sample layout's ATE models: median wall and user CPU of --repeat runs, and the ratio of
user CPU to incprune's
(grid and mcgs are approximate: their vector counts differ by design). Usage:
    python scripts/bench_vendor.py [--repeat 5] [--binary PATH] [--ate DIR ...] [--no-classic]
    python scripts/bench_vendor.py --methods [--repeat 3] [--time-limit 30]
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.ate.model import WAGERING
from atepomdp.behaviours import learn_behaviours
from atepomdp.formats.pomdp_read import read_pomdp
from atepomdp.formats.pomdp_write import write_pomdp

REPO = Path(__file__).resolve().parents[1]
BINARY = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"


@dataclass(frozen=True)
class Case:
    """One benchmark run and what the original cost on it (TIMINGS.md)."""

    problem: str
    method: str
    horizon: int | None
    original: str
    path: Path | None = None  # a model outside shared/reference/problems
    time_limit: float | None = None


CASES = [
    Case("tiger.aaai", "incprune", None, "0.30 s"),
    Case("tiger.aaai", "enum", None, "0.16 s"),
    Case("tiger.95", "incprune", None, "1.37 s"),
    Case("tiger.95", "enum", None, "1.56 s"),
    Case("1d", "incprune", None, "0.03 s"),
    Case("1d", "enum", None, "0.07 s"),
    Case("concert", "incprune", None, "0.01 s"),
    Case("ejs1", "incprune", 10, "<= 0.1 s"),
    Case("ejs2", "incprune", 10, "<= 0.1 s"),
    Case("ejs3", "incprune", 10, "<= 0.1 s"),
    Case("bridge-repair", "incprune", 10, "0.12 s"),
    Case("4x3.95", "incprune", 5, "0.01 s"),
    Case("ate4x5", "incprune", 3, "10.7 s (1279 vectors: wrong)"),
    Case("ate4x5", "incprune", None, "never converges (~45 s/epoch)"),
    Case("ate4x5.d099", "incprune", None, "16 epochs in 9:50, not converged"),
]


def reference_dir() -> Path:
    """The original pomdp-solve's reference folder: $ATEPOMDP_REFERENCE, else
    ../shared/reference beside the repository."""
    override = os.environ.get("ATEPOMDP_REFERENCE")
    return Path(override) if override else REPO.parent / "shared" / "reference"


def ate_cases(folder: Path, time_limit: float) -> list[Case]:
    """One incprune case per .POMDP in folder, to the horizon its header comment states."""
    cases = []
    for path in sorted(folder.glob("*.POMDP")):
        match = re.search(r"horizon: (\d+)", path.read_text(encoding="utf-8")[:4000])
        horizon = int(match.group(1)) if match else None
        cases.append(Case(path.stem, "incprune", horizon, "-", path, time_limit))
    return cases


def run_once(binary: Path, case: Case, folder: Path) -> tuple[float, float, float, int, int, bool]:
    """Solve once; returns wall, user CPU and total CPU seconds, vectors, epochs and
    whether the time limit stopped it."""
    pomdp = case.path or reference_dir() / "problems" / f"{case.problem}.POMDP"
    argv = [str(binary), "-pomdp", str(pomdp), "-o", str(folder / "bench"), "-method", case.method]
    if case.horizon is not None:
        argv += ["-horizon", str(case.horizon)]
    if case.time_limit is not None:
        argv += ["-time_limit", str(case.time_limit)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode == 1 and "over the memory limit" in proc.stderr:
        return wall, float("nan"), float("nan"), 0, 0, True
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}): {proc.stderr.strip()}")
    user = after.ru_utime - before.ru_utime
    cpu = user + (after.ru_stime - before.ru_stime)
    epochs = re.findall(r"Epoch: (\d+)\.\.\.(\d+) vectors", proc.stdout)
    last_epoch, vectors = (int(v) for v in epochs[-1]) if epochs else (0, 0)
    return wall, user, cpu, vectors, last_epoch, "Time limit" in proc.stdout


METHODS = ("incprune", "enum", "witness", "twopass", "linsup", "grid", "mcgs")
# horizons long enough to time, short enough for enum's cross sums; the ATE models at 3
METHOD_HORIZONS = {"tiger": 30, "tiger-95": 30, "maze-4x3": 8, "shuttle": 8, "cheese-maze": 20}


def method_cases(folder: Path, time_limit: float) -> list[tuple[str, int, list[Case]]]:
    """Per model (the project's problems, then the Sample ATE models written into folder):
    its name, states and one case per method."""
    models = [(p.stem, p) for p in sorted((REPO / "tests" / "data" / "problems").glob("*.POMDP"))]
    behaviours = learn_behaviours(layouts.load("sample"))
    for variant in ("D", "S"):
        path = folder / f"ate-sample-{variant}.POMDP"
        write_pomdp(build_ate_model(behaviours, "H", variant, rewards=WAGERING).pomdp, path)
        models.append((path.stem, path))
    out = []
    for name, path in models:
        horizon = METHOD_HORIZONS.get(name, 3 if name.startswith("ate-") else 15)
        cases = [Case(name, m, horizon, "-", path, time_limit) for m in METHODS]
        out.append((name, len(read_pomdp(path).states), cases))
    return out


def method_table(binary: Path, repeat: int, time_limit: float) -> list[tuple[str, ...]]:
    """Every method against incprune, model by model: the rows of the table."""
    rows = [("model", "states", "horizon", "method", "vectors", "wall s", "user s", "vs incprune")]
    rows[0] += ("note",)
    with tempfile.TemporaryDirectory() as tmp:
        for name, states, cases in method_cases(Path(tmp), time_limit):
            base = None
            for case in cases:
                runs = [run_once(binary, case, Path(tmp))]
                if not runs[0][5]:  # a run stopped by a limit is not repeated
                    runs += [run_once(binary, case, Path(tmp)) for _ in range(repeat - 1)]
                wall, user = (statistics.median(r[k] for r in runs) for k in (0, 1))
                vectors = runs[0][3]
                if case.method == "incprune":
                    base = (user, vectors)
                if runs[0][5]:
                    note = "stopped (time limit or memory budget)"
                elif case.method in ("grid", "mcgs"):
                    note = "approximate"
                else:
                    note = "same count" if base and vectors == base[1] else "COUNT DIFFERS"
                ratio = f"{user / base[0]:.1f}x" if base and base[0] > 0 and not runs[0][5] else "-"
                rows.append(
                    (name, str(states), str(case.horizon), case.method, str(vectors),
                     f"{wall:.3f}", f"{user:.3f}", ratio, note)
                )  # fmt: skip
                print(" | ".join(rows[-1]), file=sys.stderr, flush=True)
    return rows


def print_table(rows: list[tuple[str, ...]]) -> None:
    """Columns padded to their widest cell, a rule under the header."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for k, row in enumerate(rows):
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)))
        if k == 0:
            print("  ".join("-" * w for w in widths))


def main() -> int:
    """Run every case `--repeat` times and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--binary", type=Path, default=BINARY)
    parser.add_argument("--ate", type=Path, action="append", default=[], metavar="DIR")
    parser.add_argument("--time-limit", type=float, default=30.0, help="seconds per --ate solve")
    parser.add_argument("--no-classic", action="store_true", help="only the --ate models")
    parser.add_argument("--methods", action="store_true", help="every method against incprune")
    args = parser.parse_args()
    if args.methods:
        if not args.binary.is_file():
            print(f"solver not built at {args.binary}; run `make setup`", file=sys.stderr)
            return 1
        print_table(method_table(args.binary, args.repeat, args.time_limit))
        return 0
    cases = [] if args.no_classic else list(CASES)
    if cases and not (reference_dir() / "problems").is_dir():
        print(
            f"the classic problems are skipped: no reference folder at {reference_dir()} "
            "(set ATEPOMDP_REFERENCE=DIR); --methods benchmarks the project's own problems",
            file=sys.stderr,
        )
        cases = []
    for folder in args.ate:
        cases += ate_cases(folder, args.time_limit)
    if not args.binary.is_file():
        print(f"solver not built at {args.binary}; run `make setup`", file=sys.stderr)
        return 1
    header = ("problem", "method", "horizon", "epochs", "vectors", "wall s", "user s", "cpu s")
    header += ("original",)
    rows = [header]
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            runs = [run_once(args.binary, case, Path(tmp)) for _ in range(args.repeat)]
            wall, user, cpu = (statistics.median(r[k] for r in runs) for k in range(3))
            horizon = str(case.horizon) if case.horizon is not None else "-"
            note = "time limit" if any(r[5] for r in runs) else case.original
            rows.append(
                (case.problem, case.method, horizon, str(runs[0][4]), str(runs[0][3]),
                 f"{wall:.2f}", f"{user:.2f}", f"{cpu:.2f}", note)
            )  # fmt: skip
            print(" | ".join(rows[-1]), file=sys.stderr, flush=True)
    print_table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
