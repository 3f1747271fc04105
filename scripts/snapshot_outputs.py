"""Every shipped output in one folder, and a comparison of two such folders.

A refactoring must leave what users get byte for byte the same. This script writes, into
OUT, what the command line produces on the shipped layouts: `show` (text and PNG), `build`
of every variant (per perspective, full, with location observations), `inspect`, `solve`,
`trace` (text and PNG, per perspective and full), `simulate` of every team (CSV and
trace) and a whole `reproduce` (tables, figures, models, report). `--compare A B` lists
the files that differ; wall-clock times are masked first (they change from run to run), in
text, in CSV and Markdown columns of seconds and in JSON fields of seconds, and the run
store's folder is named by the code's version, so its name (and reproduction.json's
`results_version`) is masked too; a reproduction's lock file is not compared.

    .venv/bin/python scripts/snapshot_outputs.py OUT [--episodes 20] [--skip-reproduce] \
        [--decisions BEFORE/reproduce/models/methods.json]
    .venv/bin/python scripts/snapshot_outputs.py --compare BEFORE AFTER

Which models `reproduce` solves exactly is decided by counted work, not by the clock, so
two runs of the same code choose alike (but for a miss: an exact run forecast to fit that
the wall-clock guard stopped, which `solver.csv` marks); `--decisions` still starts the
run with an earlier run's remembered choices (its `methods.json`), e.g. to compare across
a change of the rule's constants.
"""

from __future__ import annotations

import argparse
import filecmp
import re
import shutil
import subprocess
import sys
from pathlib import Path

LAYOUTS = ("sample", "5x5a", "5x5b", "5x5c", "6x6", "7x7", "two-starts")
TEAMS = ("none", "human", "random", "distance", "ate-d", "ate-s", "ate-d-full", "ate-s-full")

# wall-clock seconds as the outputs print them: "0.42 s", "solve_seconds" columns, ...
_SECONDS = re.compile(
    r"\d+(?:\.\d+)?(?:e-?\d+)?(?:\s*\+\s*\d+(?:\.\d+)?)*(?= ?s\b| secs?\b|s\))"
)  # a sum of times too: "0.03 + 1.20 s"
_TIMED_COLUMNS = re.compile(r"(seconds|wall|time_s|solve_time|solve_s|^exact$)", re.IGNORECASE)
# the same in JSON: `"seconds": 0.03`, `"exact": "0.030"` (a time, or why there is none)
_TIMED_FIELDS = re.compile(
    r'("(?:seconds|wall_time|solve_s|exact|exact_seconds)": )("[^"]*"|[-0-9.e]+)'
)
# the run store's folder: episodes, seed and a hash of the code that simulated them
_VERSION = re.compile(r"(episodes\d+-seed\d+)-[0-9a-f]{12}")
# the same hash as reproduction.json records it
_VERSION_FIELD = re.compile(r'("results_version": )"[^"]*"')
# files a run leaves that say nothing of its results (the lock of a reproduction's folder)
_NOT_OUTPUTS = {".reproduce.lock"}


def cli(out: Path, name: str, *args: str) -> None:
    """Run `atepomdp ARGS`, keeping its stdout and stderr as OUT/NAME.{out,err}."""
    done = subprocess.run(
        [sys.executable, "-m", "atepomdp", *args], capture_output=True, text=True, check=False
    )
    (out / f"{name}.out").write_text(done.stdout)
    (out / f"{name}.err").write_text(done.stderr + f"exit {done.returncode}\n")


def snapshot(out: Path, episodes: int, reproduce: bool, decisions: Path | None = None) -> None:
    """Write every output into OUT (which must not exist yet)."""
    out.mkdir(parents=True)
    if decisions is not None:
        (out / "reproduce" / "models").mkdir(parents=True)
        shutil.copyfile(decisions, out / "reproduce" / "models" / "methods.json")
    for layout in LAYOUTS:
        cli(out, f"show-{layout}", "show", layout, "--png", str(out / f"show-{layout}.png"))
        for variant in ("D", "S"):
            for extra in ((), ("--full",), ("--location-observations",)):
                tag = "-".join([layout, variant, *(e.strip("-") for e in extra)])
                cli(out, f"build-{tag}", "build", layout, "--variant", variant,
                    *extra, "--out", str(out / f"build-{tag}"))  # fmt: skip
    models = sorted((out / "build-sample-D").glob("*.POMDP"))
    cli(out, "inspect-sample-D-H", "inspect", str(models[0]))
    cli(out, "solve-sample-D-H", "solve", str(models[0]), "--horizon", "7",
        "--out", str(out / "solve-sample-D-H"))  # fmt: skip
    for task in ("A", "B", "C", "D"):
        for belief in ("partial", "full"):
            tag = f"trace-sample-{task}-{belief}"
            cli(out, tag, "trace", "sample", "-t", task, "--belief", belief,
                "--png", str(out / f"{tag}.png"))  # fmt: skip
        cli(out, f"trace-sample-{task}-S", "trace", "sample", "-t", task, "--variant", "S")
        cli(out, f"trace-sample-{task}-full", "trace", "sample", "-t", task, "--full")
    cli(out, "trace-two-starts-anywhere", "trace", "two-starts", "-p", "H1", "-t", "A",
        "--full", "--anywhere", "--png", str(out / "trace-two-starts-anywhere.png"))  # fmt: skip
    for layout in ("sample", "5x5c", "6x6"):
        for team in TEAMS:
            for order in ("random", "arranged"):
                if team.startswith("ate-s") and order == "arranged":  # random order only
                    continue
                tag = f"simulate-{layout}-{team}-{order}"
                cli(out, tag, "simulate", layout, "--team", team, "--order", order,
                    "--episodes", "5", "--csv", str(out / f"{tag}.csv"), "--trace")  # fmt: skip
    if reproduce:
        cli(out, "reproduce", "reproduce", "--out", str(out / "reproduce"), "--jobs", "2",
            "--episodes", str(episodes))  # fmt: skip


def masked(path: Path, root: Path) -> str:
    """A text file with wall-clock numbers and the snapshot's own folder replaced, so two
    runs compare equal."""
    text = _VERSION.sub(
        r"\1-<version>", path.read_text(errors="replace").replace(str(root), "<OUT>")
    )
    if path.suffix == ".csv":
        lines = text.splitlines()
        if not lines:
            return text
        header = lines[0].split(",")
        timed = {i for i, name in enumerate(header) if _TIMED_COLUMNS.search(name)}
        rows = [
            ",".join("<t>" if i in timed else cell for i, cell in enumerate(line.split(",")))
            for line in lines
        ]
        return "\n".join(rows)
    if path.suffix == ".json":
        text = _VERSION_FIELD.sub(r'\1"<version>"', _TIMED_FIELDS.sub(r"\1<t>", text))
    if path.suffix == ".md":
        text = _mask_table_columns(text)
    return _SECONDS.sub("<t>", text)


def _mask_table_columns(text: str) -> str:
    """Markdown tables with their columns of seconds masked (headers as in CSV)."""
    lines = text.splitlines()
    timed: set[int] = set()
    for i, line in enumerate(lines):
        if not line.startswith("|"):
            timed = set()
            continue
        cells = line.strip().strip("|").split("|")
        if i + 1 < len(lines) and lines[i + 1].startswith("|---"):  # a header row
            names = [c.strip() for c in cells]
            timed = {j for j, name in enumerate(names) if _TIMED_COLUMNS.search(name)}
            continue
        if timed and not line.startswith("|---"):
            cells = ["<t>" if j in timed else c for j, c in enumerate(cells)]
            lines[i] = "|" + "|".join(cells) + "|"
    return "\n".join(lines)


def compare(before: Path, after: Path) -> int:
    """Print the files that differ or exist on one side only; the exit status."""
    sides = [
        {_VERSION.sub(r"\1-<version>", str(p.relative_to(root))): p for p in root.rglob("*")}
        for root in (before, after)
    ]
    files = [
        {k: p for k, p in side.items() if p.is_file() and p.name not in _NOT_OUTPUTS}
        for side in sides
    ]
    names = set(files[0]) | set(files[1])
    differ = []
    for name in sorted(names):
        a, b = files[0].get(name), files[1].get(name)
        if a is None or b is None:
            differ.append(f"only in {'after' if b is not None else 'before'}: {name}")
        elif not filecmp.cmp(a, b, shallow=False):
            text = a.suffix in {".csv", ".md", ".txt", ".out", ".err", ".tex", ".json"}
            if not text or masked(a, before) != masked(b, after):
                differ.append(f"differs: {name}")
    for line in differ:
        print(line)
    print(f"{len(names)} files, {len(differ)} differ")
    return 1 if differ else 0


def main() -> None:
    """Parse the command line and run."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", type=Path, help="the folder to write (new)")
    parser.add_argument("--episodes", type=int, default=20, help="reproduce's episodes")
    parser.add_argument("--skip-reproduce", action="store_true", help="everything but reproduce")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    parser.add_argument("--decisions", type=Path, help="an earlier run's methods.json")
    args = parser.parse_args()
    if args.compare:
        sys.exit(compare(*args.compare))
    if args.out is None:
        parser.error("give OUT, or --compare BEFORE AFTER")
    if args.out.exists():
        parser.error(f"{args.out} exists; give a new folder")
    snapshot(args.out, args.episodes, not args.skip_reproduce, args.decisions)


if __name__ == "__main__":
    main()
