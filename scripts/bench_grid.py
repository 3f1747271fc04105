"""Grid-solve wall times of the full ATE models, one pomdp-solve binary against another.

Per layout, the full model (`build_full_ate_model`, D unless --variant S) without and with
location observations, solved as `reproduce` solves it: `-method grid` at the model's
horizon, seeded with the run-time beliefs (`experiment.solving.runtime_beliefs`) and
fg_points = max(10000, 50 * seeds). Each binary runs each model --runs times (a solve
slower than --repeat-below seconds runs once) and the table gives the medians, wall and
user CPU (on a shared machine compare user CPU), the baseline's over the new one's as a
ratio, and whether the two wrote the same .alpha and .pg bytes.

The baseline is a binary (--baseline PATH) or a git revision of vendor/pomdp-solve built
into a temporary folder (--baseline-rev REV, e.g. 6cdee4e, the last dense grid backups);
without one only the new binary is timed. The dense backups took over 5 minutes on 7x7's
location model, so the baseline skips that model unless --long.

    .venv/bin/python scripts/bench_grid.py [--baseline-rev REV | --baseline PATH]
        [--binary PATH] [--runs 3] [--layout 7x7 ...] [--variant D] [--long]
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from atepomdp import layouts
from atepomdp.ate import AteModel, build_full_ate_model
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import AtepomdpError
from atepomdp.formats import format_pomdp
from atepomdp.solver.binary import find_binary
from atepomdp.solver.options import format_beliefs
from atepomdp.solver.pomdpsolve import BELIEFS_NAME, MODEL_NAME, PREFIX, PomdpSolve

REPO = Path(__file__).resolve().parents[1]
LONG = {("7x7", True)}  # (layout, location observations) the baseline skips unless --long
COLUMNS = (
    "layout",
    "model",
    "states",
    "obs.",
    "seeds",
    "baseline wall s",
    "new wall s",
    "ratio",
    "baseline user s",
    "new user s",
    "user ratio",
    "same output",
)


@dataclass(frozen=True)
class Timing:
    """Medians of one binary's runs on one model, and what it wrote the last time."""

    wall: float
    user: float
    runs: int
    outputs: tuple[bytes, bytes]  # .alpha, .pg

    def cell(self, which: str, wanted: int) -> str:
        """A median, with its run count when fewer than `wanted` runs (`76.1 (1 run)`)."""
        value = self.wall if which == "wall" else self.user
        return f"{value:.2f}" if self.runs >= wanted else f"{value:.2f} ({self.runs} run)"


def build_baseline(revision: str, folder: Path) -> Path:
    """vendor/pomdp-solve at `revision`, extracted with git archive and built with make."""
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", revision, "vendor/pomdp-solve"],
        capture_output=True,
        check=False,
    )
    if archive.returncode != 0:
        raise SystemExit(f"git archive {revision}: {archive.stderr.decode().strip()}")
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive.stdout, check=True)
    source = folder / "vendor" / "pomdp-solve"
    make = subprocess.run(["make", "-C", str(source), "all"], capture_output=True, text=True)
    if make.returncode != 0:
        raise SystemExit(f"building {revision}'s solver failed:\n{make.stdout}{make.stderr}")
    return source / "build" / "pomdp-solve"


def prepare(model: AteModel, folder: Path) -> tuple[list[str], int]:
    """Write the model and its seeds into `folder`; the command line after the binary and
    the number of seeds."""
    beliefs = runtime_beliefs(model)
    solver = PomdpSolve(
        "grid",
        horizon=model.horizon,
        controller=False,  # the solve itself, without every epoch's files
        fg_beliefs=beliefs,
        fg_points=max(10000, 50 * len(beliefs)),
    )
    folder.mkdir(parents=True, exist_ok=True)
    (folder / MODEL_NAME).write_text(format_pomdp(model.pomdp), encoding="utf-8")
    (folder / BELIEFS_NAME).write_text(format_beliefs(beliefs), encoding="utf-8")
    return solver.arguments(), len(beliefs)


def run(binary: Path, arguments: list[str], folder: Path, runs: int, repeat_below: float) -> Timing:
    """Solve `runs` times in `folder` (once when the first run is slower than repeat_below)."""
    walls, users = [], []
    while len(walls) < runs:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        proc = subprocess.run(
            [str(binary), *arguments], cwd=folder, capture_output=True, text=True, check=False
        )
        walls.append(time.perf_counter() - started)
        users.append(resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before.ru_utime)
        if proc.returncode != 0:
            raise SystemExit(
                f"{binary} failed ({proc.returncode}) in {folder}: {proc.stderr.strip()}"
            )
        if walls[0] > repeat_below:
            break
    outputs = ((folder / f"{PREFIX}.alpha").read_bytes(), (folder / f"{PREFIX}.pg").read_bytes())
    return Timing(statistics.median(walls), statistics.median(users), len(walls), outputs)


def ratio(old: float, new: float) -> str:
    """old / new as `42.1x`."""
    return f"{old / new:.1f}x" if new > 0 else "-"


def measure(name: str, location: bool, args: argparse.Namespace, folder: Path) -> dict[str, str]:
    """One table row: the full model of a layout, with or without location observations."""
    model = build_full_ate_model(
        learn_behaviours(layouts.load(name)), args.variant, location_observations=location
    )
    work = folder / f"{name}-{args.variant}{'-loc' if location else ''}"
    arguments, seeds = prepare(model, work)
    new = run(args.binary, arguments, work, args.runs, args.repeat_below)
    row = {
        "layout": name,
        "model": f"full {args.variant}" + (" + location" if location else ""),
        "states": str(model.pomdp.n_states),
        "obs.": str(model.pomdp.n_observations),
        "seeds": str(seeds),
        "new wall s": new.cell("wall", args.runs),
        "new user s": new.cell("user", args.runs),
    }
    skip = (name, location) in LONG and not args.long
    if args.baseline_binary is None or skip:
        reason = "skipped (--long)" if skip and args.baseline_binary else "-"
        row |= {c: reason if c == "baseline wall s" else "-" for c in COLUMNS if c not in row}
    else:
        old = run(args.baseline_binary, arguments, work, args.runs, args.repeat_below)
        row |= {
            "baseline wall s": old.cell("wall", args.runs),
            "baseline user s": old.cell("user", args.runs),
            "ratio": ratio(old.wall, new.wall),
            "user ratio": ratio(old.user, new.user),
            "same output": "yes" if old.outputs == new.outputs else "NO",
        }
    print(" | ".join(row[c] for c in COLUMNS), file=sys.stderr, flush=True)
    return row


def main() -> int:
    """Time the chosen layouts and print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--binary", type=Path, help="the new solver (default: the vendored build)")
    parser.add_argument("--baseline", type=Path, help="the solver to compare with")
    parser.add_argument("--baseline-rev", metavar="REV", help="build vendor/pomdp-solve at REV")
    parser.add_argument("--runs", type=int, default=3, help="runs per binary and model")
    parser.add_argument("--repeat-below", type=float, default=20.0, metavar="S")
    parser.add_argument("--layout", action="append", choices=layouts.names())
    parser.add_argument("--variant", choices=("D", "S"), default="D")
    parser.add_argument("--long", action="store_true", help="the baseline on 7x7 + location too")
    args = parser.parse_args()
    if args.baseline and args.baseline_rev:
        parser.error("give --baseline or --baseline-rev, not both")
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_grid-") as tmp:
        folder = Path(tmp)
        try:
            args.binary = find_binary(args.binary)
        except AtepomdpError as exc:
            raise SystemExit(f"error: {exc}") from None
        args.baseline_binary = args.baseline
        if args.baseline_rev:
            (folder / "baseline").mkdir()
            args.baseline_binary = build_baseline(args.baseline_rev, folder / "baseline")
        if args.baseline_binary is not None and not Path(args.baseline_binary).is_file():
            raise SystemExit(f"error: no baseline solver at {args.baseline_binary}")
        print(
            f"new: {args.binary}\nbaseline: {args.baseline_rev or args.baseline_binary}",
            file=sys.stderr,
        )
        try:
            for name in args.layout or layouts.names():
                for location in (False, True):
                    rows.append(measure(name, location, args, folder / "models"))
        except AtepomdpError as exc:
            raise SystemExit(f"error: {exc}") from None
    print(f"Medians of {args.runs} runs (a solve over {args.repeat_below:g} s: 1 run); "
          f"baseline {args.baseline_rev or args.baseline or 'none'}.\n")  # fmt: skip
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for row in rows:
        print("| " + " | ".join(row[c] for c in COLUMNS) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
