"""Cold and warm wall time of the full reproduction (`atepomdp reproduce`), as medians.

Cold: an empty results folder and an empty solver cache (a fresh clone's first
`make reproduce`). Warm: the same command again, with the cache and stored runs filled.
The machine is shared and its load varies, so each is run several times (`--cold N`,
`--warm N`, each cold run with its own results folder and cache) and the medians are
reported beside every run's time and the load average before it. The cold runs'
results are then compared with `scripts/snapshot_outputs.py --compare` (wall-clock times
masked): identical runs must write identical bytes. Also printed: the stage times the
command reports, the models that dominate the solving, and per layout how many models
were solved exactly and how many by the grid. Target on the project's 2-core machine:
cold <= 2 min with --jobs 2, warm about 15 s.
Every run uses one snapshot of the solver binary (copied into the scratch folder, or
--solver PATH), so a rebuild of vendor/pomdp-solve during the measurement, which would
change the cache keys, does not turn a warm run into a cold one.

    .venv/bin/python scripts/bench_reproduce.py [--jobs 2] [--cold 2] [--warm 2] \
        [--episodes 20] [--layouts ...] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
VENDORED = ROOT / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"
SNAPSHOT = ROOT / "scripts" / "snapshot_outputs.py"


def run(out: Path, cache: Path, solver: Path, args: list[str]) -> tuple[float, float, str]:
    """Run the command once; its wall time, its CPU time (itself and every process it
    started) and its summary output."""
    env = dict(os.environ, ATEPOMDP_CACHE=str(cache), ATEPOMDP_POMDP_SOLVE=str(solver))
    command = [sys.executable, "-m", "atepomdp", "reproduce", "--out", str(out), *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - began
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    if done.returncode != 0:
        sys.exit(f"reproduce failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return seconds, cpu, done.stdout.strip()


def load() -> str:
    """The 1-minute load average (other work on the machine slows every run)."""
    return f"{os.getloadavg()[0]:.2f}"


def decisions(solver: pd.DataFrame) -> str:
    """Per layout: models solved exactly / by the grid (and the planner's misses)."""
    counts = solver.groupby(["layout", "method"]).size().unstack(fill_value=0)
    if "miss" in solver.columns:
        counts["misses"] = solver.groupby("layout")["miss"].apply(lambda s: int(s.eq(True).sum()))
    return counts.to_string()


def main() -> None:
    """Measure cold runs, then warm runs on the last; report medians and compare outputs."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cold", type=int, default=2, help="cold runs (each its own cache)")
    parser.add_argument("--warm", type=int, default=2, help="warm runs after the last cold one")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--layouts", default="")
    parser.add_argument("--keep", type=Path, default=None, help="folder to keep the results in")
    parser.add_argument("--solver", type=Path, default=None, help="pomdp-solve to use")
    options = parser.parse_args()
    if options.cold < 1:
        parser.error("--cold must be at least 1")
    args = ["--jobs", str(options.jobs), "--episodes", str(options.episodes)]
    if options.layouts:
        args += ["--layouts", options.layouts]
    with tempfile.TemporaryDirectory(prefix="bench-reproduce-") as scratch:
        root = options.keep or Path(scratch)
        root.mkdir(parents=True, exist_ok=True)
        solver = options.solver
        if solver is None:
            if not VENDORED.is_file():
                sys.exit(f"vendored solver not built at {VENDORED}; run `make setup`")
            solver = Path(scratch) / "pomdp-solve"
            shutil.copy2(VENDORED, solver)
        colds: list[float] = []
        cold_cpu: list[float] = []
        outs: list[Path] = []
        output = ""
        for i in range(options.cold):
            out, cache = root / f"results-{i}", root / f"cache-{i}"
            for folder in (out, cache):
                shutil.rmtree(folder, ignore_errors=True)
            before = load()
            seconds, cpu, output = run(out, cache, solver, args)
            colds.append(seconds)
            cold_cpu.append(cpu)
            outs.append(out)
            print(
                f"cold {i}: {seconds:7.1f} s, {cpu:7.1f} s CPU  (load before: {before})", flush=True
            )
        print(f"last cold run's output:\n{output}\n")
        warms: list[float] = []
        warm_cpu: list[float] = []
        for i in range(options.warm):
            before = load()
            seconds, cpu, output = run(outs[-1], root / f"cache-{options.cold - 1}", solver, args)
            warms.append(seconds)
            warm_cpu.append(cpu)
            print(
                f"warm {i}: {seconds:7.1f} s, {cpu:7.1f} s CPU  (load before: {before})", flush=True
            )
        if warms:
            print(f"last warm run's output:\n{output}\n")
        print(
            f"cold median: {statistics.median(colds):7.1f} s, "
            f"{statistics.median(cold_cpu):7.1f} s CPU over {len(colds)} runs (target 120 s)"
        )
        if warms:
            print(
                f"warm median: {statistics.median(warms):7.1f} s, "
                f"{statistics.median(warm_cpu):7.1f} s CPU over {len(warms)} runs"
            )
        print("(a shared machine: compare the load averages above before reading the times)\n")
        table = pd.read_csv(outs[-1] / "solver.csv")
        if not table.empty:
            top = table.sort_values("seconds", ascending=False).head(10)
            total = table["seconds"].sum()
            print(f"solving: {len(table)} models, {total:.1f} s of solver time; slowest:")
            shown = [c for c in ("model", "states", "method", "vectors", "seconds") if c in table]
            print(top[shown].to_string(index=False))
            print(table.groupby(["layout", "variant"])["seconds"].sum().round(1).to_string())
            print("\ndecisions per layout:")
            print(decisions(table))
        for other in outs[:-1]:
            print(f"\ncomparing {other.name} with {outs[-1].name} (times masked):", flush=True)
            compared = [sys.executable, str(SNAPSHOT), "--compare", str(other), str(outs[-1])]
            subprocess.run(compared, check=False)


if __name__ == "__main__":
    main()
