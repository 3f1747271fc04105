"""How an ATE-POMDP is solved: the one place that chooses the method and its options.

The robots follow the value function at their beliefs, so every solve is value-only (no
controller) at horizon = longest trajectory + 2, through the solution cache. Exact
incremental pruning is exact everywhere; the grid method backs up only at the beliefs a
robot can start from and every belief reachable from them (`runtime_beliefs`, passed as
pomdp-solve's ``-fg_beliefs``), which is exact at every belief the simulation meets and
takes a fraction of a second where incprune can take minutes.

Two rules choose between them. ``auto`` (the simulation's default, `solver_for`) solves
models of up to `AUTO_MAX_STATES` states exactly (all of Sample's) and larger ones by the
grid. A `Planner` (the experiment's) tries exact incprune within a time budget and falls
back to the grid when it does not finish (`Planner.plan`); a full model gets a smaller
budget, and one of more than `FULL_EXACT_MAX_STATES` states goes to the grid at once.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.model import AteModel
from atepomdp.errors import AteError, SolverError, SolverTimeLimit
from atepomdp.pomdp.policy import AlphaVectorPolicy
from atepomdp.solver.cache import SolutionCache
from atepomdp.solver.pomdpsolve import PomdpSolve, Solution

#: the ways the simulation solves its models: exact, grid, or by size
STRATEGIES = ("auto", "incprune", "grid")
#: ``auto`` solves models up to this many states exactly (all of Sample's), larger by grid
AUTO_MAX_STATES = 25
EXACT_BUDGET_SECONDS = 10.0  # per model; beyond it the grid method is used
FULL_EXACT_BUDGET_SECONDS = 2.0  # per full model: at most the budget above
FULL_EXACT_MAX_STATES = 50  # larger full models go to the grid method directly

Cache = SolutionCache | str | bool | None
Solve = Callable[[AteModel], AlphaVectorPolicy]
#: called with each model and its `Solution` (a study's sizes and solve times)
Record = Callable[[AteModel, Solution], None]


def exact_solver(
    model: AteModel,
    *,
    binary: str | None = None,
    cache: Cache = True,
    time_limit: float | None = None,
) -> PomdpSolve:
    """Exact incremental pruning of ``model`` (within ``time_limit`` seconds if given)."""
    return PomdpSolve(
        method="incprune",
        horizon=model.horizon,
        binary=binary,
        cache=cache,
        controller=False,  # the robots follow the value function at their beliefs
        time_limit=time_limit,
    )


def grid_solver(
    model: AteModel,
    beliefs: np.ndarray | Sequence[np.ndarray] | None = None,
    *,
    binary: str | None = None,
    cache: Cache = True,
    fg_type: str | None = None,
    fg_points: int | None = None,
) -> PomdpSolve:
    """The grid method backing up at ``beliefs`` and every belief reachable from them.

    Without ``beliefs`` it is seeded with the model's `runtime_beliefs` and may use
    10000 points, or 50 per seed if that is more.
    """
    if beliefs is None:
        seeds = runtime_beliefs(model)
        fg_points = max(10000, 50 * len(seeds)) if fg_points is None else fg_points
    else:
        seeds = np.vstack(list(beliefs))
    return PomdpSolve(
        method="grid",
        horizon=model.horizon,
        binary=binary,
        cache=cache,
        controller=False,  # the robots follow the value function at their beliefs
        fg_type=fg_type,
        fg_beliefs=seeds,
        fg_points=fg_points,
    )


def solver_options(
    model: AteModel,
    method: str,
    *,
    binary: str | None = None,
    cache: Cache = True,
    time_limit: float | None = None,
) -> PomdpSolve:
    """The solver of ``model`` by one method: ``incprune`` (exact, within ``time_limit``)
    or ``grid`` (seeded with the run-time beliefs)."""
    if method == "grid":
        return grid_solver(model, binary=binary, cache=cache)
    if method == "incprune":
        return exact_solver(model, binary=binary, cache=cache, time_limit=time_limit)
    raise AteError(f"unknown method {method!r} (methods: incprune, grid)")


def _policy(solver: PomdpSolve, model: AteModel, record: Record | None) -> AlphaVectorPolicy:
    """Solve ``model`` (or fetch it from the cache), show ``record`` the solution, and
    return its policy."""
    solution = solver.solve(model.pomdp)
    if record is not None:
        record(model, solution)
    return solution.policy


def incprune(cache: Cache = True, binary: str | None = None, record: Record | None = None) -> Solve:
    """A solve function: exact incremental pruning (``record(model, solution)`` sees every
    solution)."""
    return lambda model: _policy(exact_solver(model, binary=binary, cache=cache), model, record)


def grid(cache: Cache = True, binary: str | None = None, record: Record | None = None) -> Solve:
    """A solve function: the grid method at the run-time beliefs (``record(model,
    solution)`` sees every solution)."""
    return lambda model: _policy(grid_solver(model, binary=binary, cache=cache), model, record)


def solver_for(
    method: str = "auto",
    cache: Cache = True,
    binary: str | None = None,
    record: Record | None = None,
) -> Solve:
    """The solve function of a strategy: ``incprune`` (exact everywhere), ``grid`` (exact at
    the run-time beliefs, far faster), ``auto`` (incprune up to `AUTO_MAX_STATES` states,
    else grid).

    Args:
        method: one of `STRATEGIES`.
        cache: a `SolutionCache`, a folder, True for the default cache, or None.
        binary: the pomdp-solve to run (default: the vendored build).
        record: called with each model and its solution.

    Returns:
        ``solve(model) -> AlphaVectorPolicy``.
    """
    exact = incprune(cache=cache, binary=binary, record=record)
    points = grid(cache=cache, binary=binary, record=record)
    if method == "incprune":
        return exact
    if method == "grid":
        return points
    if method == "auto":
        return lambda model: (exact if model.pomdp.n_states <= AUTO_MAX_STATES else points)(model)
    raise AteError(f"unknown method {method!r} (methods: {', '.join(STRATEGIES)})")


@dataclass(frozen=True)
class Planned:
    """What `Planner.plan` made of one model: the solution, the method that gave it, what
    became of the exact attempt (its seconds, or why there is none) and the time taken."""

    solution: Solution
    method: str
    exact: str
    seconds: float


@dataclass(frozen=True)
class Planner:
    """Exact incprune within a budget per model, else the grid: the experiment's rule.

    ``methods`` remembers the method chosen per model (by `AteModel.name`), so a later solve
    of the same model (a simulation worker's) asks for exactly the solve made before and
    finds it in the cache. Picklable (a dict and two numbers), so the workers carry it.
    """

    methods: dict[str, str] = field(default_factory=dict)
    budget: float = EXACT_BUDGET_SECONDS
    binary: str | None = None

    @property
    def fingerprint(self) -> str:
        """Equal for planners that make the same solves (the methods, budget and binary)."""
        methods = ",".join(f"{k}={v}" for k, v in sorted(self.methods.items()))
        return f"{self.budget}|{self.binary}|{methods}"

    def exact_budget(self, model: AteModel) -> float | None:
        """Seconds of exact incprune for a model; None: straight to the grid method.

        Full models get the smaller `FULL_EXACT_BUDGET_SECONDS` (never more than the
        budget), and only up to `FULL_EXACT_MAX_STATES` states (the one-task S models).
        On Sample exact incprune finished on 2 of the 12 full models of 57 states and
        more within 2 s, and an epoch begun before the limit ran on to the solver's
        deadline (about 30 s more, then SIGINT): trying them cost the cold run minutes.
        `scripts/bench_full_models.py` measures their exact solves instead.
        """
        if not model.full:
            return self.budget
        if model.pomdp.n_states > FULL_EXACT_MAX_STATES:
            return None
        return min(self.budget, FULL_EXACT_BUDGET_SECONDS)

    def options(self, model: AteModel, method: str) -> PomdpSolve:
        """The solver of one model by one method (the cache key depends on it)."""
        limit = (self.exact_budget(model) or self.budget) if method == "incprune" else None
        return solver_options(model, method, binary=self.binary, time_limit=limit)

    def run(
        self, model: AteModel, method: str | None = None, keep_time_limited: bool = True
    ) -> Solution:
        """Solve (or fetch) one model with its chosen method (incprune unless told, or
        grid for a model whose exact budget is none); ``keep_time_limited=False`` raises
        `SolverTimeLimit` for an exact attempt that ran out of its budget."""
        default = "incprune" if self.exact_budget(model) is not None else "grid"
        chosen = method or self.methods.get(model.name, default)
        return self.options(model, chosen).solve(model.pomdp, keep_time_limited=keep_time_limited)

    def solve(self, model: AteModel) -> AlphaVectorPolicy:
        """A policy bank's `solve(model) -> policy`."""
        return self.run(model).policy

    def plan(self, model: AteModel, known: str | None = None) -> Planned:
        """Exact incprune within the model's budget, else the grid method.

        ``known`` is a method remembered from an earlier run of the same model, budget
        and binary: a model whose exact solve ran out of time is not retried.
        """
        began = time.perf_counter()
        budget = self.exact_budget(model)
        method = known or ("incprune" if budget is not None else "grid")
        failed = ""
        solution: Solution | None = None
        try:
            # an exact attempt that runs out of time is not read: on 7x7 its last epoch is
            # a gigabyte of vectors that took three times the budget to parse, then was
            # dropped
            solution = self.run(model, method, keep_time_limited=False)
        except SolverTimeLimit:
            pass
        except SolverError as exc:  # e.g. stopped at the deadline in the middle of an epoch
            if method != "incprune":
                raise
            failed = str(exc).splitlines()[0]
        if method == "incprune" and (solution is None or solution.time_limited):
            method = "grid"
            solution = self.run(model, "grid")
        assert solution is not None
        if method == "incprune":
            exact = f"{solution.wall_time:.3f}"
        elif budget is None:  # what became of the exact attempt
            exact = f"not tried (> {FULL_EXACT_MAX_STATES} states)"
        else:
            exact = f"did not finish in {budget:g} s" + (f" ({failed})" if failed else "")
        seconds = solution.wall_time if solution.cached else time.perf_counter() - began
        return Planned(solution, method, exact, float(seconds))
