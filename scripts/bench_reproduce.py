"""Cold and warm wall time of the full reproduction (`atepomdp reproduce`).

Cold: an empty results folder and an empty solver cache (a fresh clone's first
`make reproduce`). Warm: the same command again, with the cache and stored runs filled.
Prints both times, the stage times the command reports, and the models that dominate
the solving. Targets on the project's 2-core machine: cold <= 10 min, warm <= 1 min.
Both runs use one snapshot of the solver binary (copied into the scratch folder, or
--solver PATH), so a rebuild of vendor/pomdp-solve during the measurement, which would
change the cache keys, does not turn the warm run into a cold one.

    .venv/bin/python scripts/bench_reproduce.py [--jobs 2] [--episodes 20] [--layouts ...]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

VENDORED = Path(__file__).resolve().parents[1] / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"


def run(out: Path, cache: Path, solver: Path, args: list[str]) -> tuple[float, str]:
    """Run the command once; its wall time and its summary output."""
    env = dict(os.environ, ATEPOMDP_CACHE=str(cache), ATEPOMDP_POMDP_SOLVE=str(solver))
    command = [sys.executable, "-m", "atepomdp", "reproduce", "--out", str(out), *args]
    began = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - began
    if done.returncode != 0:
        sys.exit(f"reproduce failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return seconds, done.stdout.strip()


def main() -> None:
    """Measure cold then warm, and report the dominating models."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--layouts", default="")
    parser.add_argument("--keep", type=Path, default=None, help="results folder to keep")
    parser.add_argument("--solver", type=Path, default=None, help="pomdp-solve to use")
    options = parser.parse_args()
    args = ["--jobs", str(options.jobs), "--episodes", str(options.episodes)]
    if options.layouts:
        args += ["--layouts", options.layouts]
    with tempfile.TemporaryDirectory(prefix="bench-reproduce-") as scratch:
        root = Path(scratch)
        out = options.keep or root / "results"
        cache = root / "cache"
        solver = options.solver
        if solver is None:
            if not VENDORED.is_file():
                sys.exit(f"vendored solver not built at {VENDORED}; run `make setup`")
            solver = root / "pomdp-solve"
            shutil.copy2(VENDORED, solver)
        cold, cold_output = run(out, cache, solver, args)
        warm, warm_output = run(out, cache, solver, args)
        print(f"cold: {cold:7.1f} s  (target 600 s)\n{cold_output}\n")
        print(f"warm: {warm:7.1f} s  (target 60 s)\n{warm_output}\n")
        solver = pd.read_csv(out / "solver.csv")
        if not solver.empty:
            top = solver.sort_values("seconds", ascending=False).head(10)
            total = solver["seconds"].sum()
            print(f"solving: {len(solver)} models, {total:.1f} s of solver time; slowest:")
            print(top[["model", "states", "method", "vectors", "seconds"]].to_string(index=False))
            print(solver.groupby(["layout", "variant"])["seconds"].sum().round(1).to_string())


if __name__ == "__main__":
    main()
