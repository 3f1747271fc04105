"""Benchmark the sparse form on the ring (`atepomdp.pomdp.examples.ring`): writing, reading
and solving a model of 10^4 (or more) states.

One row per size: states, non-zero T entries, file size, the seconds (untraced) and peak
Python memory (tracemalloc) of `write_pomdp` and of `read_pomdp(sparse=True)`, and the wall
seconds and peak resident memory of the vendored solver's grid method, seeded with the
2H + 1 corner beliefs within H steps of the start (`-fg_beliefs`, `-fg_points 2H+1`,
`-horizon H`), and of its parser alone (`-parse_only`). Usage:
    python scripts/bench_sparse.py [--states 10000 100000] [--horizon 12] [--binary PATH]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
BINARY = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"


def measured(work: Callable[[], Any]) -> tuple[float, float]:
    """(seconds, peak MB of Python allocations) of a call: timed in one run, its memory
    traced in a second (tracing slows allocations down several times)."""
    began = time.perf_counter()
    work()
    seconds = time.perf_counter() - began
    tracemalloc.start()
    try:
        work()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return seconds, peak / 2**20


def solver_run(argv: list[str]) -> tuple[float, float]:
    """(wall seconds, peak resident MB) of one solver run in its own process."""
    probe = (
        "import resource, subprocess, sys, time; t = time.perf_counter(); "
        "done = subprocess.run(sys.argv[1:], capture_output=True, text=True); "
        "w = time.perf_counter() - t; "
        "sys.exit(done.stderr) if done.returncode else "
        "print(w, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe, *argv], capture_output=True, text=True, check=True
    )
    wall, rss_kb = done.stdout.split()
    return float(wall), int(rss_kb) / 1024


def bench(states: int, horizon: int, binary: Path, work: Path) -> str:
    """One row for a ring of ``states`` cells."""
    from atepomdp.formats.pomdp_read import read_pomdp
    from atepomdp.formats.pomdp_write import write_pomdp
    from atepomdp.pomdp.examples import ring
    from atepomdp.solver.options import format_beliefs

    model = ring(states)
    path = work / f"ring{states}.POMDP"
    write_s, write_mb = measured(lambda: write_pomdp(model, path))
    read_s, read_mb = measured(lambda: read_pomdp(path, sparse=True))
    corners = np.zeros((2 * horizon + 1, states))
    corners[np.arange(2 * horizon + 1), np.arange(-horizon, horizon + 1) % states] = 1.0
    beliefs = work / f"ring{states}.belief"
    beliefs.write_text(format_beliefs(corners))
    parse_s, parse_mb = solver_run([str(binary), "-pomdp", str(path), "-parse_only", "true"])
    grid = ["-method", "grid", "-horizon", str(horizon), "-fg_beliefs", str(beliefs)]
    points = ["-fg_points", str(2 * horizon + 1), "-o", str(work / f"ring{states}")]
    solve_s, solve_mb = solver_run([str(binary), "-pomdp", str(path), *grid, *points])
    nnz = sum(t.nnz for t in model.T)
    return (
        f"| {states} | {nnz} | {path.stat().st_size / 1e6:.2f} MB "
        f"| {write_s:.2f} s, {write_mb:.0f} MB | {read_s:.2f} s, {read_mb:.0f} MB "
        f"| {parse_s:.2f} s, {parse_mb:.0f} MB | {solve_s:.2f} s, {solve_mb:.0f} MB |"
    )


def main() -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, nargs="+", default=[10_000])
    parser.add_argument("--horizon", type=int, default=12)
    parser.add_argument("--binary", type=Path, default=BINARY)
    args = parser.parse_args()
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    print(
        "| states | T entries | file | write | read (sparse) | solver parse | grid solve |\n"
        "|---|---|---|---|---|---|---|"
    )
    with tempfile.TemporaryDirectory() as folder:
        for states in args.states:
            print(bench(states, args.horizon, args.binary, Path(folder)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
