"""Solve every ATE-POMDP the robots need, before any simulation runs.

For each layout the D models (one per perspective) and the S models (one per perspective
and set of remaining tasks), and for the full-model teams the full ones, are built, written
as `.POMDP`, and solved through the solution cache by `atepomdp.ate.planning`'s rule:
exact incremental pruning while its forecast cost (counted from the epochs' vector counts)
fits a per-model budget, else the grid method seeded with every belief the robot can start
from. The solver table keeps the rule's forecast, decision and exact attempt per model.
Where exact incprune finished, the grid policy of the largest models is solved too and its
values at those beliefs are compared with the exact ones.

The simulation owns how a robot uses its policies; this stage only supplies the `solve`
function of its policy banks (`Planner.solve`, with the methods chosen here), so the
simulation workers ask for exactly the solves made here and find them in the cache.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from atepomdp import _io, layouts
from atepomdp._lifetime import worker_pool
from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.build import build_ate_model, build_full_ate_model
from atepomdp.ate.model import FULL, AteModel, model_name
from atepomdp.ate.planning import (
    EXACT_BUDGET_SECONDS,
    OUTCOME_COLUMNS,
    ExactOutcome,
    KnownSolution,
    Planner,
)
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import SolverError
from atepomdp.experiment.grid import Configuration
from atepomdp.formats import format_pomdp, write_pomdp
from atepomdp.layouts import Layout
from atepomdp.simulation import teams
from atepomdp.solver.binary import binary_identity, find_binary
from atepomdp.solver.pomdpsolve import Solution

SOLVER_COLUMNS: tuple[str, ...] = (
    "model",
    "layout",
    "variant",
    "perspective",
    "tasks",
    "states",
    "observations",
    "method",
    "vectors",
    "seconds",
    *OUTCOME_COLUMNS,
    "check",
)


@dataclass(frozen=True)
class ModelSpec:
    """Which ATE-POMDP: layout, variant D/S, perspective, and (S only) its tasks.

    A full model holds every perspective: its perspective is `FULL`.
    """

    layout: str
    variant: str
    perspective: str
    tasks: tuple[str, ...] | None = None

    @property
    def full(self) -> bool:
        """Whether this is the single model of every perspective."""
        return self.perspective == FULL

    @property
    def name(self) -> str:
        """A file name stem: `sample-D-H`, `7x7-S-A-BCD`, `7x7-D-full`, `7x7-S-full-ABC`
        (the `AteModel.name` of the model it builds)."""
        return model_name(self.layout, self.variant, self.perspective, self.tasks)


def needed_models(layout_name: str, variants: Iterable[str]) -> list[ModelSpec]:
    """Every model a robot of these variants (`D`, `S`, `D-full`, `S-full`) can ask for.

    D-full is one model of every perspective and task; S-full one per remaining-task set
    (`atepomdp.ate.bank.FullAtePolicies`), largest first.
    """
    layout = layouts.load(layout_name)
    entries: list[ModelSpec] = []
    for variant in variants:
        if variant == "D-full":
            entries.append(ModelSpec(layout.name, "D", FULL))
            continue
        if variant == "S-full":
            every = list(layout.tasks)
            for size in range(len(every), 0, -1):
                for chosen in itertools.combinations(every, size):
                    entries.append(ModelSpec(layout.name, "S", FULL, tuple(chosen)))
            continue
        for perspective in layout.perspectives():
            if variant == "D":
                entries.append(ModelSpec(layout.name, "D", perspective))
                continue
            others = [t for t in layout.tasks if t != perspective]
            for size in range(len(others), 0, -1):
                for tasks in itertools.combinations(others, size):
                    entries.append(ModelSpec(layout.name, "S", perspective, tuple(tasks)))
    return entries


def build(entry: ModelSpec) -> AteModel:
    """Build the model an entry names, from the layout's learned behaviours."""
    behaviours = learn_behaviours(layouts.load(entry.layout))
    if entry.full:
        return build_full_ate_model(behaviours, entry.variant, tasks=entry.tasks)
    return build_ate_model(behaviours, entry.perspective, entry.variant, tasks=entry.tasks)


@dataclass
class SolvedModels:
    """The solver table (one row per model), the planner with the chosen methods, the files."""

    table: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=SOLVER_COLUMNS))
    solver: Planner = field(default_factory=Planner)
    files: list[Path] = field(default_factory=list)
    reused: int = 0  # models taken from an earlier run (nothing solved, not even from cache)
    #: their names: the only files a run did not just write itself
    reused_models: set[str] = field(default_factory=set)


def _grid_check(solver: Planner, model: AteModel, exact: Solution) -> float:
    """Largest |V_grid(b) − V_exact(b)| over the start beliefs."""
    grid = solver.run(model, "grid")
    beliefs = runtime_beliefs(model)
    exact_values = np.array([exact.policy.value(b) for b in beliefs])
    grid_values = np.array([grid.policy.value(b) for b in beliefs])
    return float(np.max(np.abs(grid_values - exact_values)))


def decision_key(model: AteModel, solver: Planner) -> str:
    """What a remembered method choice depends on: the model's text, the rule (budget and
    constants) and the binary."""
    binary = binary_identity(find_binary(solver.binary))
    text = format_pomdp(model.pomdp)
    return hashlib.sha256(f"{text}|{solver.rule}|{binary}".encode()).hexdigest()


@dataclass(frozen=True)
class SolvedModel:
    """One model's part of a run's solve: its table row, method and files, and what the
    run remembers of it (decision key, where the cache keeps its solution)."""

    row: dict[str, Any]
    method: str
    files: list[Path]
    located: KnownSolution | None
    key: str = ""


def solve_model(
    entry: ModelSpec,
    solver: Planner,
    known: ExactOutcome | None,
    check: bool,
    folder: Path,
    model: AteModel | None = None,
) -> SolvedModel:
    """Solve one model (`Planner.plan`: exact while its forecast fits the budget, else
    grid); write its files; its table row, method, files and where the cache keeps it.

    `known` is the outcome remembered from an earlier run of the same model, rule and
    binary: a model the rule sent to the grid is not tried again. `model` is the entry's
    model when the caller has built it already.
    """
    model = build(entry) if model is None else model
    planned = solver.plan(model, known)
    solution, method = planned.solution, planned.method
    difference = float("nan")
    if check and method == "incprune":
        try:
            difference = _grid_check(solver, model, solution)
        except SolverError:
            difference = float("nan")
    folder.mkdir(parents=True, exist_ok=True)
    # checked whenever a later run resumes from them (`model_file_problems`): no disk syncs
    write_pomdp(model.pomdp, folder / f"{entry.name}.POMDP", durable=False)
    files = [folder / f"{entry.name}.POMDP", *solution.write(folder / entry.name, durable=False)]
    row = dict(
        model=entry.name,
        layout=entry.layout,
        variant=entry.variant,
        perspective=entry.perspective,
        tasks="".join(entry.tasks or model.tasks),
        states=model.pomdp.n_states,
        observations=model.pomdp.n_observations,
        method=method,
        vectors=solution.n_vectors,
        seconds=round(planned.seconds, 3),
        **planned.outcome.row(),
        check=difference,
    )
    return SolvedModel(row, method, files, solver.locate(model, method, solution))


def _solve_remembering(
    entry: ModelSpec, solver: Planner, memory: dict[str, dict[str, Any]], check: bool, folder: Path
) -> SolvedModel:
    """`solve_model`, or its remembered outcome when this exact model was solved before.

    The memory (MODELS_DIR/methods.json) maps a model's decision key to the method chosen
    and its table row; when the model's files are still in place nothing is solved again
    (the simulation workers then fetch the policy from the solver cache).
    """
    model = build(entry)
    key = decision_key(model, solver)
    known = memory.get(key)
    if isinstance(known, dict) and "row" in known:
        files = [folder / f"{entry.name}.{suffix}" for suffix in ("POMDP", "alpha", "pg")]
        if all(f.is_file() for f in files[:2]):
            row = dict(known["row"], reused=True)
            return SolvedModel(
                row, str(known["method"]), [f for f in files if f.is_file()], None, key
            )
    solved = solve_model(entry, solver, _outcome(known), check, folder, model)
    return replace(solved, key=key)


def _outcome(known: object) -> ExactOutcome | None:
    """The rule's outcome in a remembered table row, or None when it has none."""
    row = known.get("row") if isinstance(known, dict) else None
    if not isinstance(row, dict) or not all(c in row for c in OUTCOME_COLUMNS):
        return None
    try:
        return ExactOutcome(
            decision=str(row["decision"]),
            predicted=_number(row["predicted"]),
            epochs=int(row["exact_epochs"]),
            seconds=_number(row["exact_seconds"]),
            miss=bool(row["miss"]),
            reason=str(row["reason"]),
        )
    except (TypeError, ValueError):
        return None


def _number(value: object) -> float:
    """A remembered number (None, as JSON writes NaN, is NaN)."""
    return float("nan") if value is None else float(value)  # type: ignore[arg-type]


def _jsonable(row: dict[str, Any]) -> dict[str, Any]:
    """A table row with NaN as None, for JSON."""
    return {k: (None if isinstance(v, float) and v != v else v) for k, v in row.items()}


def configuration_models(configs: Sequence[Configuration]) -> list[tuple[ModelSpec, bool]]:
    """Every model these configurations' robots can use, in a fixed order, each with
    whether it is the largest of its layout, variant and perspective (whose grid policy
    is checked against the exact one)."""
    variants: dict[str, list[str]] = {}
    for config in configs:
        team = teams.get(config.team)
        if not team.ate:
            continue
        variant = team.bank_name()
        if variant not in variants.setdefault(config.layout, []):
            variants[config.layout].append(variant)
    entries: list[tuple[ModelSpec, bool]] = []
    for layout_name, wanted in variants.items():
        seen: set[tuple[str, str]] = set()
        for entry in needed_models(layout_name, sorted(wanted)):
            first = (entry.variant, entry.perspective) not in seen  # the largest of its kind
            seen.add((entry.variant, entry.perspective))
            entries.append((entry, first))
    return entries


def _largest_first(entry: ModelSpec, layout: Layout) -> tuple[int, int, int]:
    """A sort key that puts the largest models first without building them: full models,
    then by the layout's cells, then by the tasks (a model holds a trajectory per task)."""
    tasks = len(entry.tasks) if entry.tasks is not None else len(layout.tasks)
    return (-int(entry.full), -layout.n_rows * layout.n_cols, -tasks)


def prepare_policies(
    configs: Sequence[Configuration],
    models_dir: Path,
    budget: float = EXACT_BUDGET_SECONDS,
    binary: str | None = None,
    jobs: int = 1,
) -> SolvedModels:
    """Build, write and solve every model these configurations' robots can use.

    Runs `jobs` solves at a time, largest models first; the table is in a fixed order.
    The chosen methods are remembered in MODELS_DIR/methods.json for later runs.
    """
    solver = Planner(budget=budget, binary=binary)
    entries = configuration_models(configs)
    memory_path = Path(models_dir) / "methods.json"
    memory: dict[str, dict[str, Any]] = {}
    if memory_path.is_file():
        try:
            memory = dict(json.loads(memory_path.read_text()))
        except (ValueError, TypeError):
            memory = {}
    results: dict[str, SolvedModel] = {}
    work = [
        (entry, solver, memory, check, Path(models_dir) / entry.layout) for entry, check in entries
    ]
    if jobs <= 1:
        for args in work:
            results[args[0].name] = _solve_remembering(*args)
    else:
        loaded = {name: layouts.load(name) for name in dict.fromkeys(e.layout for e, _ in entries)}
        for layout in loaded.values():
            learn_behaviours(layout)  # once here: the forked workers inherit them
        order = sorted(work, key=lambda a: _largest_first(a[0], loaded[a[0].layout]))
        with worker_pool(jobs) as pool:  # stopped at once on an interruption or failure
            futures = {a[0].name: pool.submit(_solve_remembering, *a) for a in order}
            for name, future in futures.items():
                results[name] = future.result()
    rows, files, reused_models = [], [], set()
    for entry, _ in entries:
        solved = results[entry.name]
        row = dict(solved.row)
        if row.pop("reused", False):
            reused_models.add(entry.name)
        rows.append(row)
        files += solved.files
        solver.methods[entry.name] = solved.method
        if solved.located is not None:
            solver.solutions[entry.name] = solved.located
        memory[solved.key] = {"method": solved.method, "row": _jsonable(row)}
    if entries:
        memory_path.parent.mkdir(parents=True, exist_ok=True)
        _io.write_text(memory_path, json.dumps(memory, indent=1, sort_keys=True) + "\n")
    table = pd.DataFrame(rows, columns=list(SOLVER_COLUMNS))
    table["check"] = pd.to_numeric(table["check"], errors="coerce")
    return SolvedModels(
        table=table,
        solver=solver,
        files=files,
        reused=len(reused_models),
        reused_models=reused_models,
    )
