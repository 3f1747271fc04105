"""How the ATE-POMDPs grow with the world: the per-perspective models against the full one.

For each (side, objects) of the ladder and several seeds, a random square layout is made
and its D models are built and solved, one measurement per set of models (``per-
perspective``: one per start and object; ``full``: the single model of every
perspective) and method (``grid`` seeded with the run-time beliefs, as the simulation
solves them; ``incprune``, exact). A measurement records the models' states (summed and
the largest), the grid's seed beliefs, the seconds to build the models, make the seeds and
solve them (``seconds``, their sum, is the cost; for a stopped measurement, when it was
stopped), the vectors, and the peak memory of the
whole process tree (the measuring process and the solver).

Each measurement runs in a child process watched from here: it is stopped when its cost
passes ``hard_limit`` seconds or the tree holds more than ``memory_mb`` of memory (the
solver's own guard, ATEPOMDP_SOLVE_MEMORY_MB, is set to half of it: one set of vectors,
and pruning it takes about as much again), and each process gets an address-space limit
as a backstop. A set of models *fits* when it was solved within ``time_limit`` seconds and
the memory. Once a set and method was stopped on every seed of a size, the larger sizes
are not tried (`skip`). Times depend on the machine and its load: these rows are
measurements, not reproducible numbers.
"""

from __future__ import annotations

import contextlib
import hashlib
import multiprocessing
import os
import resource
import tempfile
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any, ClassVar

import pandas as pd

from atepomdp.errors import AtepomdpError, ExperimentError
from atepomdp.experiment.studies.kinds import StudyKind, Task, register

#: (side, objects) of the square layouts measured, smallest first
LADDER: tuple[tuple[int, int], ...] = (
    (5, 4),
    (6, 5),
    (7, 6),
    (9, 7),
    (11, 8),
    (13, 9),
    (15, 10),
    (17, 11),
    (20, 12),
)
MODEL_SETS: tuple[str, ...] = ("per-perspective", "full")
METHODS: tuple[str, ...] = ("grid", "incprune")
#: what became of a measurement
OUTCOMES = ("solved", "time", "memory", "failed", "not tried")
POLL_SECONDS = 0.05
EXTRA_MESSAGE = "install the optional extra: pip install 'atepomdp[studies]'"

SCALING_COLUMNS: tuple[tuple[str, str], ...] = (
    ("task", "string"),
    ("side", "int64"),
    ("objects", "int64"),
    ("replicate", "int64"),
    ("layout_seed", "int64"),
    ("models", "string"),
    ("method", "string"),
    ("n_models", "int64"),
    ("states", "int64"),
    ("states_max", "int64"),
    ("observations", "int64"),
    ("seeds", "int64"),
    ("learn_s", "float64"),
    ("build_s", "float64"),
    ("seeds_s", "float64"),
    ("solve_s", "float64"),
    ("seconds", "float64"),
    ("vectors", "int64"),
    ("vectors_max", "int64"),
    ("peak_mb", "float64"),
    ("outcome", "string"),
    ("detail", "string"),
    ("fits", "bool"),
)


def layout_seed(seed: int, side: int, objects: int, replicate: int) -> int:
    """The generator seed of one layout of the ladder, from SHA-256 of its place alone."""
    digest = hashlib.sha256(f"{seed}|{side}|{objects}|{replicate}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


@register
@dataclass(frozen=True)
class ScalingStudy(StudyKind):
    """Model sizes and solve costs of the per-perspective and full D models as worlds grow."""

    name: ClassVar[str] = "scaling"
    columns: ClassVar[tuple[tuple[str, str], ...]] = SCALING_COLUMNS
    timed: ClassVar[bool] = True

    ladder: tuple[tuple[int, int], ...] = LADDER
    replicates: int = 3
    seed: int = 0
    model_sets: tuple[str, ...] = MODEL_SETS
    methods: tuple[str, ...] = METHODS
    time_limit: float = 10.0  # a set fits when solved within this many seconds
    hard_limit: float = 30.0  # a measurement is stopped when its cost passes this
    memory_mb: float = 8192.0  # ... or its processes hold more than this

    def __post_init__(self) -> None:
        """Refuse sets, methods or limits the study does not know."""
        for what, given, known in (
            ("model set", self.model_sets, MODEL_SETS),
            ("method", self.methods, METHODS),
        ):
            unknown = [g for g in given if g not in known]
            if unknown:
                raise ExperimentError(f"unknown {what}(s) {', '.join(unknown)}")
        if not 0 < self.time_limit <= self.hard_limit or self.memory_mb <= 0:
            raise ExperimentError("limits: 0 < time_limit <= hard_limit and memory_mb > 0")
        if self.replicates < 1:
            raise ExperimentError(f"replicates must be at least 1, not {self.replicates}")

    def parameters(self) -> dict[str, Any]:
        """Every parameter (the ladder too: a skipped size depends on the smaller ones)."""
        return {
            "ladder": [list(step) for step in self.ladder],
            "replicates": self.replicates,
            "seed": self.seed,
            "model_sets": list(self.model_sets),
            "methods": list(self.methods),
            "time_limit": self.time_limit,
            "hard_limit": self.hard_limit,
            "memory_mb": self.memory_mb,
        }

    def tasks(self) -> list[Task]:
        """One task per (size, replicate, model set, method), smallest sizes first."""
        out = []
        for side, objects in self.ladder:
            for replicate in range(self.replicates):
                for models in self.model_sets:
                    for method in self.methods:
                        params = {
                            "side": side,
                            "objects": objects,
                            "replicate": replicate,
                            "layout_seed": layout_seed(self.seed, side, objects, replicate),
                            "models": models,
                            "method": method,
                        }
                        key = f"{side}x{side}-k{objects}-r{replicate}-{models}-{method}"
                        out.append(Task(key, params))
        return out

    def skip(self, task: Task, finished: pd.DataFrame) -> str | None:
        """Not tried when this set and method was stopped (or not tried) on every
        replicate of a smaller size."""
        if finished.empty:
            return None
        p = task.params
        same = finished[(finished["models"] == p["models"]) & (finished["method"] == p["method"])]
        smaller = same[same["side"] < p["side"]]
        for side, group in smaller.groupby("side"):
            if not (group["outcome"] == "solved").any():
                return f"stopped on every layout of side {side}"
        return None

    def skipped(self, task: Task, reason: str) -> pd.DataFrame:
        """A row saying the solve was not tried, and why, with the models' sizes (built,
        not solved, under the same limits)."""
        found = measure_guarded({**task.params, "sizes_only": True}, self)
        if found.get("outcome") != "solved":  # even building them did not fit
            reason = f"{reason}; building the models: {found.get('detail', '')}"
        sizes: dict[str, Any] = {
            k: found[k] for k in ("n_models", "states", "states_max", "observations") if k in found
        }
        return self._frame(task, {**sizes, "outcome": "not tried", "detail": reason})

    def run(self, task: Task) -> pd.DataFrame:
        """Measure one set of models by one method in a watched child process."""
        return self._frame(task, measure_guarded(dict(task.params), self))

    def _frame(self, task: Task, found: dict[str, Any]) -> pd.DataFrame:
        """One row of the study's columns (NaN or -1 for what was not reached)."""
        row: dict[str, Any] = {"task": task.key, **task.params}
        for column, kind in SCALING_COLUMNS:
            if column not in row:
                row[column] = found.get(column, _missing(kind))
        solved = row["outcome"] == "solved"
        row["fits"] = bool(
            solved and row["seconds"] <= self.time_limit and row["peak_mb"] <= self.memory_mb
        )
        return pd.DataFrame([row], columns=self.column_names())


def _missing(kind: str) -> Any:
    """The value of a column a measurement did not reach."""
    return {"int64": -1, "float64": float("nan"), "string": "", "bool": False}[kind]


def measure_guarded(spec: dict[str, Any], study: ScalingStudy) -> dict[str, Any]:
    """Run `measure` in a child process, stopping it at the study's limits.

    The clock starts when the child has learned the layout's behaviours (learning is not
    the models' cost). Returns what the child reported, with ``outcome``, ``detail`` and
    ``peak_mb`` (the largest resident memory of the child and its solver, polled every
    `POLL_SECONDS`).
    """
    try:
        import psutil
    except ImportError as exc:
        raise ExperimentError(
            f"the scaling study watches memory with psutil ({exc}); {EXTRA_MESSAGE}"
        ) from None
    context = multiprocessing.get_context("spawn")
    receive, send = context.Pipe(duplex=False)
    found: dict[str, Any] = {}
    peak = 0.0
    with tempfile.TemporaryDirectory(prefix="atepomdp-scaling-") as scratch:
        child = context.Process(
            target=_child, args=(spec, study.memory_mb, scratch, send), daemon=True
        )
        child.start()
        send.close()
        watched = psutil.Process(child.pid)
        started: float | None = None
        outcome = ""
        try:
            while True:
                while receive.poll():
                    try:
                        message = receive.recv()
                    except EOFError:
                        break
                    found.update(message)
                    if "learn_s" in message and started is None:
                        started = time.perf_counter()
                if "outcome" in found or not child.is_alive():
                    break
                rss = _tree_rss(psutil, watched)
                peak = max(peak, rss)
                if rss > study.memory_mb:
                    outcome = "memory"
                    found["detail"] = f"held {rss:.0f} MB, over {study.memory_mb:g} MB"
                elif started is not None and time.perf_counter() - started > study.hard_limit:
                    outcome = "time"
                    found["detail"] = f"not done in {study.hard_limit:g} s"
                if outcome:
                    _kill_tree(psutil, watched)
                    if started is not None:  # a stopped set's cost is at least this
                        found["seconds"] = time.perf_counter() - started
                    break
                time.sleep(POLL_SECONDS)
        finally:
            if child.is_alive():
                _kill_tree(psutil, watched)
            child.join(5)
            receive.close()
    if outcome:
        found["outcome"] = outcome
    elif "outcome" not in found:
        found.update(outcome="failed", detail=f"the measuring process ended ({child.exitcode})")
    # polled, not getrusage: a forked process's maximum starts at its parent's size
    found["peak_mb"] = peak
    return found


def _tree_rss(psutil: Any, process: Any) -> float:
    """Resident memory of a process and its descendants, in MB (0 for those gone)."""
    total = 0
    with contextlib.suppress(psutil.Error):
        for p in [process, *process.children(recursive=True)]:
            with contextlib.suppress(psutil.Error):
                total += p.memory_info().rss
    return total / 1048576.0


def _kill_tree(psutil: Any, process: Any) -> None:
    """Kill a process started here and the processes it started, by their ids."""
    with contextlib.suppress(psutil.Error):
        for p in [*process.children(recursive=True), process]:
            with contextlib.suppress(psutil.Error):
                p.kill()


def _child(spec: dict[str, Any], memory_mb: float, scratch: str, send: Connection) -> None:
    """The measuring process: limits set, `measure` run, each stage's facts sent back."""
    tempfile.tempdir = scratch  # the solver's scratch files go where the parent cleans up
    os.environ["ATEPOMDP_SOLVE_MEMORY_MB"] = f"{memory_mb / 2:g}"
    limit = int(memory_mb * 1.5 * 1048576)
    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        measure(spec, send.send)
        outcome: dict[str, Any] = {"outcome": "solved", "detail": ""}
    except MemoryError:
        outcome = {"outcome": "memory", "detail": "out of address space"}
    except AtepomdpError as exc:
        line = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        kind = "memory" if "memory limit" in line else "failed"
        outcome = {"outcome": kind, "detail": line[:300]}
    send.send(outcome)
    send.close()


def measure(spec: dict[str, Any], report: Any) -> None:
    """Build and solve one set of a random layout's D models; ``report(dict)`` after each
    stage (learn, build, then the running sums after each model)."""
    from atepomdp.ate.beliefs import runtime_beliefs
    from atepomdp.ate.build import build_ate_model, build_full_ate_model
    from atepomdp.ate.planning import exact_solver, grid_solver
    from atepomdp.behaviours import learn_behaviours
    from atepomdp.layouts.generator import random_layout

    side, objects = int(spec["side"]), int(spec["objects"])
    layout = random_layout(side, side, objects, 1, seed=int(spec["layout_seed"]))
    began = time.perf_counter()
    behaviours = learn_behaviours(layout)
    report({"learn_s": time.perf_counter() - began})
    began = time.perf_counter()
    if spec["models"] == "full":
        models = [build_full_ate_model(behaviours, "D")]
    else:
        models = [build_ate_model(behaviours, p, "D") for p in layout.perspectives()]
    build_s = time.perf_counter() - began
    states = [m.pomdp.n_states for m in models]
    totals: dict[str, Any] = {
        "n_models": len(models),
        "states": sum(states),
        "states_max": max(states),
        "observations": max(m.pomdp.n_observations for m in models),
        "build_s": build_s,
        "seeds": 0,
        "seeds_s": 0.0,
        "solve_s": 0.0,
        "vectors": 0,
        "vectors_max": 0,
    }
    report(totals)
    if spec.get("sizes_only"):
        return
    for model in models:
        if spec["method"] == "grid":
            began = time.perf_counter()
            seeds = runtime_beliefs(model)
            totals["seeds_s"] += time.perf_counter() - began
            totals["seeds"] += len(seeds)
            points = max(10000, 50 * len(seeds))  # the simulation's grid (`grid_solver`)
            solver = grid_solver(model, seeds, cache=None, fg_points=points)
        else:
            solver = exact_solver(model, cache=None)
        solution = solver.solve(model.pomdp)
        totals["solve_s"] += solution.wall_time
        totals["vectors"] += solution.n_vectors
        totals["vectors_max"] = max(totals["vectors_max"], solution.n_vectors)
        totals["seconds"] = totals["build_s"] + totals["seeds_s"] + totals["solve_s"]
        report(totals)
