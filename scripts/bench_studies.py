"""Throughput of the studies at scale: team episodes per second of the random-layout study
(chapter 4's teams), on 1 and 2 workers, serially / in processes and on a Dask
LocalCluster; the median of several runs, each in a fresh folder (so nothing is resumed;
a Dask run's time includes starting its cluster).

    .venv/bin/python scripts/bench_studies.py [--layouts 8] [--episodes 10] [--runs 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time

from atepomdp.experiment.studies import Engine, GeneralisationStudy, StudyStore, run_study

ENGINES = (
    ("serial (1 process)", Engine("serial")),
    ("processes, 2 workers", Engine("processes", 2)),
    ("Dask LocalCluster, 1 worker", Engine("dask", 1)),
    ("Dask LocalCluster, 2 workers", Engine("dask", 2)),
)


def main() -> None:
    """Run the study on every engine ``--runs`` times; print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=8)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=7, help="the study's seed (its layouts)")
    args = parser.parse_args()
    study = GeneralisationStudy(layouts=args.layouts, episodes=args.episodes, seed=args.seed)
    configurations = len(study.configurations("x"))
    episodes = args.layouts * configurations * args.episodes
    print(
        f"{args.layouts} random layouts x {configurations} team configurations x "
        f"{args.episodes} episodes = {episodes} team episodes per run; median of {args.runs}"
    )
    print()
    print("| engine | seconds (median) | episodes/s (median) | runs (s) |")
    print("|---|---:|---:|---|")
    for label, engine in ENGINES:
        seconds = []
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory(prefix="bench-studies-") as folder:
                began = time.perf_counter()
                done = run_study(study, StudyStore(folder, study), engine)
                seconds.append(time.perf_counter() - began)
                assert done.ran == args.layouts, done
            print(f"{label}: {seconds[-1]:.1f} s", file=sys.stderr, flush=True)
        median = statistics.median(seconds)
        runs = ", ".join(f"{s:.1f}" for s in seconds)
        print(f"| {label} | {median:.1f} | {episodes / median:.1f} | {runs} |", flush=True)


if __name__ == "__main__":
    main()
