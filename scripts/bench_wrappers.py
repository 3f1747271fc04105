"""Model in memory -> usable policy: atepomdp's bridge against pomdp_py's ``vi_pruning``,
both running the same vendored pomdp-solve with the same options.

Models: tiger (incprune until it converges), the Sample layout's start model (25 states,
incprune at its horizon) and the full models of Sample (113 states) and 7x7 (281 states),
solved by the grid method seeded with the simulation's run-time beliefs. Ours times
``PomdpSolve(...).solve(model)`` (file written, solver run, policy read); pomdp_py's times
``vi_pruning(agent, ...)`` on the agent ``to_pomdp_py`` made beforehand (a pomdp_py user's
model in memory). Medians over --runs runs; a pomdp_py run over --pomdp-py-limit seconds is
not repeated. The values V(b0) of both policies at the model's start belief are compared.
Prints a Markdown table.

    .venv/bin/python scripts/bench_wrappers.py [--runs 3] [--pomdp-py-limit 120]
        [--only tiger sample sample-full 7x7-full]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from atepomdp import layouts
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.build import build_ate_model, build_full_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.formats.pomdp_write import format_pomdp
from atepomdp.pomdp.examples import tiger
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.solver.binary import find_binary
from atepomdp.solver.options import format_beliefs
from atepomdp.solver.pomdpsolve import PomdpSolve

COLUMNS = (
    "model",
    "states",
    "method",
    "ours s",
    "pomdp_py s",
    "ratio",
    "our file",
    "their file",
    "V(b0) ours",
    "V(b0) pomdp_py",
    "|ΔV|",
)


@dataclass(frozen=True)
class Case:
    """One model and how both sides solve it."""

    name: str
    model: TabularPOMDP
    method: str
    horizon: int | None
    beliefs: np.ndarray | None = None

    def options(self) -> dict[str, Any]:
        """Our solver's options."""
        extra: dict[str, Any] = {}
        if self.beliefs is not None:
            extra = {"fg_beliefs": self.beliefs, "fg_points": self.points}
        return {"method": self.method, "horizon": self.horizon, **extra}

    @property
    def points(self) -> int:
        """The grid's point budget (the simulation's rule)."""
        return max(10000, 50 * len(self.beliefs)) if self.beliefs is not None else 0


def cases(only: set[str] | None) -> Iterator[Case]:
    """The benchmark's models, built on demand."""
    if not only or "tiger" in only:
        yield Case("tiger", tiger(), "incprune", None)
    sample = learn_behaviours(layouts.load("sample"))
    if not only or "sample" in only:
        start = build_ate_model(sample, "H")
        yield Case("sample H (D)", start.pomdp, "incprune", start.horizon)
    for name, behaviours in (("sample-full", sample), ("7x7-full", None)):
        if only and name not in only:
            continue
        if behaviours is None:
            behaviours = learn_behaviours(layouts.load("7x7"))
        full = build_full_ate_model(behaviours, "D")
        yield Case(
            f"{name.split('-')[0]} full (D)",
            full.pomdp,
            "grid",
            full.horizon,
            runtime_beliefs(full),
        )


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Send file descriptor 1 (the solver pomdp_py starts prints there) to /dev/null."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def ours(case: Case, binary: Path) -> tuple[float, float]:
    """Seconds and V(b0) of one solve through atepomdp."""
    started = time.perf_counter()
    solution = PomdpSolve(binary=binary, controller=False, **case.options()).solve(case.model)
    seconds = time.perf_counter() - started
    return seconds, float(solution.policy.value(case.model.start))


def theirs(case: Case, binary: Path, agent: Any) -> tuple[float, float, int]:
    """Seconds, V(b0) and the .pomdp file's size of one vi_pruning run."""
    import pomdp_py

    with tempfile.TemporaryDirectory(prefix="bench-pomdp-py-") as folder:
        here = os.getcwd()
        os.chdir(folder)
        try:
            options: list[str] = ["-method", case.method]
            if case.horizon is not None:
                options += ["-horizon", str(case.horizon)]
            if case.beliefs is not None:
                Path("seeds.belief").write_text(format_beliefs(case.beliefs))
                options += ["-fg_beliefs", "seeds.belief", "-fg_points", str(case.points)]
            started = time.perf_counter()
            with quiet_stdout():
                policy = pomdp_py.vi_pruning(
                    agent,
                    str(binary),
                    discount_factor=case.model.discount,
                    options=options,
                    pomdp_name="bench",
                )
            seconds = time.perf_counter() - started
            size = Path("bench.pomdp").stat().st_size
        finally:
            os.chdir(here)
    return seconds, float(policy.value(agent.belief)), size


def median_of(runs: int, run: Callable[[], tuple]) -> tuple[float, tuple]:
    """The median seconds of ``runs`` runs and the last run's other results."""
    times, last = [], ()
    for _ in range(runs):
        seconds, *rest = run()
        times.append(seconds)
        last = tuple(rest)
    return statistics.median(times), last


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--pomdp-py-limit", type=float, default=120.0)
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args(argv)
    binary = find_binary()
    try:
        from atepomdp.interop.pomdp_py import to_pomdp_py

        to_pomdp_py(tiger())
        have_pomdp_py = True
    except Exception as exc:  # the extra is optional: the table then has our side only
        print(f"pomdp_py not usable ({exc}); timing atepomdp only", file=sys.stderr)
        have_pomdp_py = False
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for case in cases(set(args.only) if args.only else None):
        our_seconds, (our_value,) = median_of(args.runs, lambda c=case: ours(c, binary))
        our_file = len(format_pomdp(case.model).encode())
        row = {
            "model": case.name,
            "states": str(case.model.n_states),
            "method": case.method,
            "ours s": f"{our_seconds:.3f}",
            "pomdp_py s": "-",
            "ratio": "-",
            "our file": f"{our_file / 1e3:.1f} kB",
            "their file": "-",
            "V(b0) ours": f"{our_value:.6f}",
            "V(b0) pomdp_py": "-",
            "|ΔV|": "-",
        }
        if have_pomdp_py:
            started = time.perf_counter()
            agent = to_pomdp_py(case.model)
            build = time.perf_counter() - started
            first, value, size = theirs(case, binary, agent)
            times = [first]
            if first <= args.pomdp_py_limit:
                times += [theirs(case, binary, agent)[0] for _ in range(args.runs - 1)]
            their_seconds = statistics.median(times)
            note = "" if len(times) == args.runs else f" (1 run, over {args.pomdp_py_limit:g} s)"
            row.update(
                {
                    "pomdp_py s": f"{their_seconds:.3f}{note}",
                    "ratio": f"{their_seconds / our_seconds:.1f}x",
                    "their file": f"{size / 1e6:.2f} MB",
                    "V(b0) pomdp_py": f"{value:.6f}",
                    "|ΔV|": f"{abs(value - our_value):.2g}",
                }
            )
            print(f"{case.name}: to_pomdp_py took {build:.2f} s (not timed)", file=sys.stderr)
        print("| " + " | ".join(row[c] for c in COLUMNS) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
