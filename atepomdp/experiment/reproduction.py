"""The whole of chapter 4 in one call: prepare the policies, run the grid, run the sweep.

The stages run in a fixed order: every policy the robots need is solved through the
solver cache first (so parallel simulation workers only read the cache), then the
main experiment at c = 1 and the robot teams at every other cost of the sweep (run
together: the worker of a policy bank runs its configurations at every cost, loading the
bank once and simulating the collision-free episodes once; progress and times are still
reported per stage, the sweep's after the main experiment's), then
Appendix B's 8 intentions on the Two-Starts layout and the simulation's location-
observation study (`atepomdp.simulation.studies.location_study`, one layout per worker,
its frame stored beside the episodes so a warm run reads it back). The fidelity
comparison with the dissertation's tables reads the main experiment, or with
``fidelity_episodes`` other than the tables' episodes the same configurations re-run
with that many episodes (their own store); the timing study runs on Sample with as many.
"""

from __future__ import annotations

import hashlib
import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from atepomdp import _io, layouts
from atepomdp._lifetime import worker_count, worker_pool
from atepomdp.ate.build import build_full_ate_model
from atepomdp.ate.planning import EXACT_BUDGET_SECONDS
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import ExperimentError, ResumeWarning, SolverFileError
from atepomdp.experiment.appendix_b import AppendixB, appendix_b
from atepomdp.experiment.grid import Configuration, experiment_grid
from atepomdp.experiment.runner import (
    Simulator,
    gather,
    result_path,
    run_configurations,
    run_missing,
    store_folder,
)
from atepomdp.experiment.simulate import Simulation
from atepomdp.experiment.solving import ModelSpec, SolvedModels, prepare_policies
from atepomdp.experiment.solving import build as build_model
from atepomdp.experiment.sweep import sweep_grid
from atepomdp.formats import format_pomdp
from atepomdp.formats.alpha import read_alpha
from atepomdp.formats.pg import read_pg
from atepomdp.simulation import teams
from atepomdp.simulation.studies import (
    LOCATION_COLUMNS,
    LOCATION_CONFIGURATIONS,
    location_study,
    timing_study,
)
from atepomdp.solver.binary import binary_identity, find_binary

STUDY_LAYOUTS: tuple[str, ...] = layouts.APPENDIX_B  # studied besides the plan's layouts
# the location study's full-model robot only where its full model has at most this many
# states: every layout's, 7x7's (281 states, |Z| 6 -> 71 with locations) the largest; its
# grid solve with locations takes ~1.2 s (scripts/bench_grid.py), and its share of the
# study ~3.5 s cold; larger ones are untimed
STUDY_FULL_MAX_STATES = 300

Progress = Callable[[str, int], Callable[[Configuration, bool], None]]
"""progress(stage, total) -> on_done(config, cached), called once per stage."""

Preparer = Callable[..., SolvedModels]
"""prepare(ate_configs, models_dir, budget=..., jobs=...) -> SolvedModels."""


@dataclass(frozen=True)
class Plan:
    """What to reproduce: layouts, episodes, seed, costs, parallelism, where to store.

    Checked when made (`ExperimentError`): whole episodes >= 1 (not a float), a seed
    >= 0, jobs >= 1, whole costs >= 0 and a finite budget > 0.
    """

    out: Path
    layouts: tuple[str, ...]
    episodes: int = 20
    seed: int = 0
    jobs: int = 1
    costs: tuple[int, ...] = tuple(range(11))
    base_cost: int = 1
    budget: float = EXACT_BUDGET_SECONDS
    location_study: bool = True
    fidelity_episodes: int = 20  # episodes of the fidelity comparison and the timing study

    def __post_init__(self) -> None:
        problems = []
        if not _whole(self.episodes, 1):
            problems.append(f"episodes must be a whole number >= 1, not {self.episodes!r}")
        if not _whole(self.seed, 0):
            problems.append("the seed must be a whole number >= 0")
        if not _whole(self.jobs, 1):
            problems.append("jobs must be a whole number >= 1")
        if not self.costs or not all(_whole(c, 0) for c in (*self.costs, self.base_cost)):
            problems.append("collision costs must be whole numbers >= 0, at least one")
        budget = self.budget
        if not isinstance(budget, (int, float)) or not math.isfinite(budget) or budget <= 0:
            problems.append(f"the solve budget must be finite seconds > 0, not {budget}")
        if problems:
            raise ExperimentError("bad reproduction plan: " + "; ".join(problems))


def _whole(value: object, low: int) -> bool:
    """Whether ``value`` is an int (not a bool, not a float) of at least ``low``."""
    return isinstance(value, int) and not isinstance(value, bool) and value >= low


@dataclass
class Reproduction:
    """The numbers a report is written from, and how long each stage took."""

    results: pd.DataFrame
    sweep_results: pd.DataFrame
    solved: SolvedModels
    seconds: dict[str, float] = field(default_factory=dict)
    appendix_b: AppendixB | None = None
    location: pd.DataFrame | None = None
    location_note: str = ""
    files: list[Path] = field(default_factory=list)  # every stored result and model file
    fidelity: pd.DataFrame | None = None  # the episodes the fidelity comparison reads
    timing: pd.DataFrame | None = None  # the timing study's rows (Sample in the plan)


# the parts of the package that do not change a simulated episode
_NOT_RESULTS = ("report", "cli", "data", "render.py", "__main__.py")


def results_version(binary: str | None = None) -> str:
    """A short hash of everything an episode depends on: the package's code and layouts
    (not the report or the CLI) and the solver binary; names the run store, so results of
    older code are never resumed as if they were current."""

    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*")):
        relative = path.relative_to(package)
        if not path.is_file() or path.suffix not in (".py", ".txt"):
            continue
        if relative.parts[0] in _NOT_RESULTS or "__pycache__" in relative.parts:
            continue
        digest.update(relative.as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(binary_identity(find_binary(binary)).encode())
    return digest.hexdigest()[:12]


def configurations(plan: Plan) -> tuple[list[Configuration], list[Configuration]]:
    """The main grid at the base cost, and the sweep's extra configurations."""
    base = experiment_grid(plan.layouts, collision_cost=plan.base_cost)
    return base, sweep_grid(base, plan.costs)


def run_reproduction(
    plan: Plan,
    *,
    simulate: Simulator | None = None,
    prepare: Preparer = prepare_policies,
    progress: Progress | None = None,
) -> Reproduction:
    """Run every stage of the plan (resuming from the store) and return its numbers.

    What an earlier run left is used only when it checks: a stored result file
    (`runner.check_result`), a location-study file, a model's files under OUT/models
    (`model_file_problems`); what does not is made again, with a `ResumeWarning`.
    """
    base, sweep = configurations(plan)
    jobs = worker_count(plan.jobs)
    store = store_folder(Path(plan.out) / "runs", plan.episodes, plan.seed, results_version())
    seconds: dict[str, float] = {}

    started = time.perf_counter()
    ate = [c for c in base if teams.get(c.team).ate]
    models = Path(plan.out) / "models"
    solved = prepare(ate, models, budget=plan.budget, jobs=jobs)
    if _remove_bad_model_files(solved, models):
        solved = prepare(ate, models, budget=plan.budget, jobs=jobs)
    seconds["solve"] = time.perf_counter() - started
    if simulate is None:
        simulate = Simulation(solved.solver)

    # one run of both stages: the worker task of a policy bank runs its configurations at
    # the base cost and at every cost of the sweep, so it loads the bank's policies once and
    # the sweep takes the base cost's collision-free episodes as they are
    began = time.perf_counter()
    staged = _Stages([("experiments", base), ("cost sweep", sweep)], progress, began)
    run_missing(
        [*base, *sweep],
        episodes=plan.episodes,
        seed=plan.seed,
        store=store,
        jobs=jobs,
        simulate=simulate,
        on_done=staged.done,
    )
    seconds.update(staged.seconds(time.perf_counter()))
    results = gather(base, store)
    sweep_results = gather(sweep, store)
    files = [*solved.files, *(result_path(store, c) for c in (*base, *sweep))]
    if (models / "methods.json").is_file():
        files.append(models / "methods.json")
    fidelity = results
    if plan.fidelity_episodes != plan.episodes:
        began = time.perf_counter()
        fidelity_store = store_folder(
            Path(plan.out) / "runs", plan.fidelity_episodes, plan.seed, results_version()
        )
        on_done = progress("fidelity", len(base)) if progress is not None else None
        fidelity = run_configurations(
            base,
            episodes=plan.fidelity_episodes,
            seed=plan.seed,
            store=fidelity_store,
            jobs=plan.jobs,
            simulate=simulate,
            on_done=on_done,
        )
        files += [result_path(fidelity_store, c) for c in base]
        seconds["fidelity"] = time.perf_counter() - began
    timing = None
    if "sample" in plan.layouts:
        began = time.perf_counter()
        banks = simulate.bank if isinstance(simulate, Simulation) else None
        timing = timing_study(
            episodes=plan.fidelity_episodes,
            seed=plan.seed,
            policies=None if banks is None else (lambda name: banks("sample", name)),
        )
        seconds["timing study"] = time.perf_counter() - began
    began = time.perf_counter()
    appendix = appendix_b(cache=True)
    seconds["appendix B"] = time.perf_counter() - began
    location, note = None, "Not run (`--no-location-study`)."
    if plan.location_study:
        began = time.perf_counter()
        studied = (*plan.layouts, *(n for n in STUDY_LAYOUTS if n not in plan.layouts))
        location = location_frame(studied, plan.episodes, plan.seed, store, jobs)
        files += [location_path(store, n) for n in studied]
        left_out = [n for n in studied if len(study_configurations(n)) < 3]
        note = (
            f"The full-model robot (ate-d-full) is left out of the study on {', '.join(left_out)}: "
            f"its full model has more than {STUDY_FULL_MAX_STATES} states, beyond the largest "
            "whose grid solve with location observations was timed (7x7's: 281 states, "
            "|Z| 6 → 71, about a second)."
            if left_out
            else ""
        )
        seconds["location study"] = time.perf_counter() - began
    return Reproduction(
        results,
        sweep_results,
        solved,
        seconds,
        appendix,
        location,
        note,
        fidelity=fidelity,
        timing=timing,
        files=files,
    )


class _Stages:
    """Progress and times of stages whose configurations run together: each stage's
    progress starts once the stage before it is done (a finished configuration of a later
    stage waits until then), and a stage's time runs until its last configuration."""

    def __init__(
        self,
        stages: Sequence[tuple[str, Sequence[Configuration]]],
        progress: Progress | None,
        began: float,
    ) -> None:
        self.stages = [(name, list(configs)) for name, configs in stages]
        self.progress = progress
        self.stage_of = {
            c: i for i, (_, configs) in reversed(list(enumerate(stages))) for c in configs
        }
        self.left = [len(configs) for _, configs in self.stages]
        self.finished: list[list[tuple[Configuration, bool]]] = [[] for _ in self.stages]
        self.ended: list[float] = []  # when each stage's last configuration was done
        self.began = began
        self.current = -1
        self.callback: Callable[[Configuration, bool], None] | None = None
        self._advance()

    def _advance(self) -> None:
        """Start the next stages' progress while the current one has nothing left."""
        while self.current < len(self.stages) - 1 and (
            self.current < 0 or self.left[self.current] == 0
        ):
            if self.current >= 0:
                self.ended.append(time.perf_counter())
            self.current += 1
            name, configs = self.stages[self.current]
            self.callback = self.progress(name, len(configs)) if self.progress else None
            for config, cached in self.finished[self.current]:
                self._count(config, cached)

    def _count(self, config: Configuration, cached: bool) -> None:
        """One configuration of the current stage is done."""
        self.left[self.current] -= 1
        if self.callback is not None:
            self.callback(config, cached)

    def done(self, config: Configuration, cached: bool) -> None:
        """`on_done` of the run: count it now or when its stage starts."""
        stage = self.stage_of[config]
        if stage == self.current:
            self._count(config, cached)
            self._advance()
        else:
            self.finished[stage].append((config, cached))

    def seconds(self, now: float) -> dict[str, float]:
        """Each stage's time: from the end of the one before to its last configuration."""
        ends = [*self.ended, now][: len(self.stages)]
        while len(ends) < len(self.stages):
            ends.append(now)
        starts = [self.began, *ends[:-1]]
        return {
            name: end - start
            for (name, _), start, end in zip(self.stages, starts, ends, strict=True)
        }


def model_spec(row: dict[str, Any]) -> ModelSpec:
    """The model a solver-table row describes (its tasks name the model only for S)."""
    tasks = tuple(str(row["tasks"])) if row["variant"] == "S" else None
    return ModelSpec(str(row["layout"]), str(row["variant"]), str(row["perspective"]), tasks)


def model_file_problems(row: dict[str, Any], folder: Path) -> str:
    """What is wrong with one model's files in ``folder`` ("" when they check): the
    `.POMDP` must be the text of the model this run builds, the `.alpha` (and the `.pg`,
    when there) must parse, with one value per state, actions and successors of the
    model's sizes, as many vectors as the table says."""
    spec = model_spec(row)
    if spec.name != row["model"]:
        return f"the table's row names {row['model']}, not {spec.name}"
    model = build_model(spec).pomdp
    stem = folder / spec.name
    try:
        if Path(f"{stem}.POMDP").read_text() != format_pomdp(model):
            return f"{stem}.POMDP is not the model this run builds"
        alpha = read_alpha(f"{stem}.alpha")
        pg = read_pg(f"{stem}.pg") if Path(f"{stem}.pg").exists() else None
    except (OSError, UnicodeDecodeError, SolverFileError) as exc:
        return str(exc)
    if alpha.n_states != model.n_states or alpha.actions.max() >= model.n_actions:
        return f"{stem}.alpha does not fit the model's {model.n_states} states"
    if len(alpha.actions) != int(row["vectors"]):
        return f"{stem}.alpha holds {len(alpha.actions)} vectors, the table says {row['vectors']}"
    if pg is not None and (
        pg.successors.shape != (len(alpha.actions), model.n_observations)
        or pg.actions.max() >= model.n_actions
    ):
        return f"{stem}.pg does not fit the model's sizes"
    return ""


def _remove_bad_model_files(solved: SolvedModels, models: Path) -> bool:
    """Remove the files of every model taken from an earlier run whose files do not check
    (`model_file_problems`), with a `ResumeWarning` each; whether there were any (they are
    then solved again). The files this run just wrote from its solutions are not read."""
    bad = False
    for row in solved.table.to_dict("records"):
        if row["model"] not in solved.reused_models:
            continue
        folder = models / str(row["layout"])
        problem = model_file_problems(row, folder)
        if not problem:
            continue
        warnings.warn(
            f"the model files of {row['model']} under {folder} do not check ({problem}): "
            "solving it again",
            ResumeWarning,
            stacklevel=3,
        )
        for suffix in ("POMDP", "alpha", "pg"):
            (folder / f"{row['model']}.{suffix}").unlink(missing_ok=True)
        bad = True
    return bad


def study_configurations(layout: str) -> list[tuple[str, str]]:
    """The location study's (team, belief) pairs on one layout: all of the study's own,
    less the full-model robot where its model is larger than `STUDY_FULL_MAX_STATES`."""
    full = build_full_ate_model(learn_behaviours(layouts.load(layout)), "D")
    if full.pomdp.n_states <= STUDY_FULL_MAX_STATES:
        return list(LOCATION_CONFIGURATIONS)
    return [(t, b) for t, b in LOCATION_CONFIGURATIONS if not teams.get(t).full]


def _study_one(layout: str, episodes: int, seed: int) -> pd.DataFrame:
    """The location study of one layout (a worker's task)."""
    chosen = study_configurations(layout)
    return location_study([layout], episodes=episodes, seed=seed, configurations=chosen)


def _cells(layout: str) -> int:
    """The cells of a shipped layout (how long its study takes, roughly)."""
    grid = layouts.load(layout)
    return grid.n_rows * grid.n_cols


def location_path(store: Path, layout: str) -> Path:
    """The file holding one layout's location-study rows."""
    return Path(store) / "location" / f"{layout}.csv"


def check_location(path: Path, layout: str) -> str:
    """What is wrong with a stored location-study file ("" when it is whole): the study's
    columns, this layout on every row, one row per (team, belief) and location option."""
    try:
        frame = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, ValueError, pd.errors.ParserError) as exc:
        return f"it does not read as CSV ({exc.__class__.__name__})"
    if tuple(frame.columns) != tuple(LOCATION_COLUMNS):
        return "its columns are not the study's"
    expected = {(t, b, loc) for t, b in study_configurations(layout) for loc in (False, True)}
    found = list(zip(frame["team"], frame["belief"], frame["location_observations"], strict=True))
    if (frame["layout"].astype(str) != layout).any() or sorted(map(str, found)) != sorted(
        map(str, expected)
    ):
        return f"its rows are not one per (team, belief) and location option of {layout}"
    return ""


def location_frame(
    layouts: Sequence[str], episodes: int, seed: int, store: Path, jobs: int = 1
) -> pd.DataFrame:
    """The location study's rows for these layouts, each layout's read back from the store
    when an earlier run of the same code, episodes and seed wrote it (and it checks)."""
    frames: dict[str, pd.DataFrame] = {}
    todo = []
    for layout in layouts:
        path = location_path(store, layout)
        if path.is_file():
            damage = check_location(path, layout)
            if not damage:
                frames[layout] = pd.read_csv(path)
                continue
            warnings.warn(
                f"{path} is not a whole result ({damage}): running it again",
                ResumeWarning,
                stacklevel=2,
            )
            path.unlink()
        todo.append(layout)

    def keep(layout: str, frame: pd.DataFrame) -> None:
        """Store one layout's rows atomically and remember them."""
        path = location_path(store, layout)
        path.parent.mkdir(parents=True, exist_ok=True)
        _io.write_csv(path, frame)
        frames[layout] = pd.read_csv(path)  # the same dtypes as resumed

    if jobs <= 1 or len(todo) <= 1:
        for layout in todo:
            keep(layout, _study_one(layout, episodes, seed))
    else:
        with worker_pool(jobs) as pool:
            # the largest layouts first, so that no worker is left with a long one at the end
            heavy_first = sorted(todo, key=lambda n: -_cells(n))
            futures = {n: pool.submit(_study_one, n, episodes, seed) for n in heavy_first}
            for layout in todo:
                keep(layout, futures[layout].result())
    return pd.concat([frames[n] for n in layouts], ignore_index=True)
