"""How an ATE-POMDP is solved: the one place that chooses the method and its options.

The robots follow the value function at their beliefs, so every solve is value-only (no
controller) at horizon = longest trajectory + 2, through the solution cache. Exact
incremental pruning is exact everywhere; the grid method backs up only at the beliefs a
robot can start from and every belief reachable from them (`runtime_beliefs`, passed as
pomdp-solve's ``-fg_beliefs``), which is exact at every belief the simulation meets and
takes a fraction of a second where incprune can take minutes.

Two rules choose between them. ``auto`` (the simulation's default, `solver_for`) solves
models of up to `AUTO_MAX_STATES` states exactly (all of Sample's) and larger ones, or
ones with a noisy sensor, by the grid. A `Planner` (the experiment's) runs exact incprune
while its forecast of the whole solve stays within the budget, and stops it for the grid
as soon as it does not (`Planner.plan`); a full model gets a smaller budget, and one of
more than `FULL_EXACT_MAX_STATES` states goes to the grid at once.

The forecast (`ExactForecast`) counts work instead of timing it: from the vector counts
of the epochs finished so far (what pomdp-solve prints after each epoch) it predicts the
cost of the remaining ones, in seconds of this project's machine through one measured
constant (`SECONDS_PER_WORK`). It depends on the model and those counts alone, never on
the clock, so identical runs decide alike whatever the machine's load; the wall-clock
limit an exact run still carries (`guard_seconds` of its budget) is only a guard
against a forecast gone badly wrong, and a run that hits it is reported as a miss.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from atepomdp.ate.beliefs import runtime_beliefs
from atepomdp.ate.model import AteModel
from atepomdp.errors import AteError, SolverError, SolverFileError, SolverTimeLimit, SolveStopped
from atepomdp.formats.alpha import parse_alpha
from atepomdp.formats.pomdp_write import content_digest
from atepomdp.pomdp.policy import AlphaVectorPolicy
from atepomdp.solver.binary import binary_identity, find_binary
from atepomdp.solver.cache import SolutionCache
from atepomdp.solver.pomdpsolve import PomdpSolve, Solution
from atepomdp.solver.process import EpochStat

#: the ways the simulation solves its models: exact, grid, or by size
STRATEGIES = ("auto", "incprune", "grid")
#: ``auto`` solves models up to this many states exactly (all of Sample's), larger by grid
AUTO_MAX_STATES = 25
#: per model: an exact solve forecast to cost more goes to the grid. Small, because the
#: grid, backing up at every belief the robots can meet, gives the same values and actions
#: there: on the 40 costliest exact solves of the reproduction (2405 beliefs), no value
#: differed by more than 3e-14 and no action differed, at a hundredth of the time
EXACT_BUDGET_SECONDS = 1.0
FULL_EXACT_BUDGET_SECONDS = 2.0  # per full model: at most the budget above
FULL_EXACT_MAX_STATES = 50  # larger full models go to the grid method directly
#: CPU seconds of one unit of `epoch_work` on the project's 2-core machine: about the
#: median of CPU seconds / work over the epochs of at least 0.05 s CPU of the 604 models
#: `reproduce` tries exactly, each run to 10 s, measured with
#: `scripts/calibrate_planning.py gather` (CPU, not wall time: the machine is shared);
#: `evaluate` gives 3.9e-7 over 329 such epochs, 3.5e-7 over the 312 where an epoch's
#: CPU is its printed seconds' share of its own run's. The median, since stopping a solve
#: that would fit costs only the grid's fraction of a second, while one let run on past
#: its budget costs its whole solve
SECONDS_PER_WORK = 3.5e-7
#: how fast the forecast's growth slows: each epoch's growth factor is the previous one
#: to this power (0: no more growth, 1: steady geometric growth). The ATE models' sets
#: keep growing by a factor of about 3 for several epochs before they level off. Replayed
#: on the measured runs, 0.85 lets 424 of the 604 models finish exactly in 12 s of CPU,
#: one of them past twice its budget (3.1 s); 0.7 let 501 finish in 29 s, three of them
#: past twice the budget (up to 3.9 s)
GROWTH_DECAY = 0.85
#: an exact run forecast to fit its budget is still stopped at this many times the budget
#: of wall time, and never sooner than `GUARD_MIN_SECONDS` (a guard against a badly wrong
#: forecast, counted as a miss). Generous, so that on a loaded machine (a load average of
#: 10 on the 2 cores gives a process a fifth of a core) a solve that fits still finishes
GUARD_FACTOR = 5.0
GUARD_MIN_SECONDS = 20.0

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


def _small_and_certain(model: AteModel) -> bool:
    """Whether ``auto`` solves ``model`` exactly: at most `AUTO_MAX_STATES` states, and
    every observation certain (a noisy sensor makes the exact value function's vectors
    multiply beyond reach, while the grid stays fast)."""
    O = model.pomdp.O  # noqa: E741
    return model.pomdp.n_states <= AUTO_MAX_STATES and bool(np.all((O == 0) | (O == 1)))


def solver_for(
    method: str = "auto",
    cache: Cache = True,
    binary: str | None = None,
    record: Record | None = None,
) -> Solve:
    """The solve function of a strategy: ``incprune`` (exact everywhere), ``grid`` (exact at
    the run-time beliefs, far faster), ``auto`` (incprune up to `AUTO_MAX_STATES` states
    with certain observations, else grid).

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
        return lambda model: (exact if _small_and_certain(model) else points)(model)
    raise AteError(f"unknown method {method!r} (methods: {', '.join(STRATEGIES)})")


def guard_seconds(budget: float) -> float:
    """The wall-clock limit of an exact run with this budget (`GUARD_FACTOR`)."""
    return max(GUARD_FACTOR * budget, GUARD_MIN_SECONDS)


def epoch_work(states: int, actions: int, vectors: int) -> float:
    """Counted work of one exact epoch that ends with ``vectors`` vectors: vectors × states
    × actions.

    Each vector is built and tested over the states in its action's cross sums, then again
    in the union over the actions. Across the reproduction's models an epoch's CPU time
    follows this product within a factor of about 3 (one standard deviation; finer
    counts, with the previous set's size or the observations, fitted no better).
    """
    return float(vectors) * float(states) * float(actions)


@dataclass
class ExactForecast:
    """The cost of a whole exact solve, forecast from the vector counts of its epochs.

    Fed each finished epoch's vector count (`add`), it keeps the counted work done so far
    and forecasts the rest: the sets keep growing, by the last epoch's growth factor with
    its logarithm shrunk by `GROWTH_DECAY` each epoch (the ATE models' sets grow fast,
    then level off as the person's trajectories end), every epoch up to the horizon.
    An epoch whose error bound is 0 (its set did not change) is the run's last. `overruns`
    says whether the forecast exceeds the budget while epochs remain: the planner's
    signal to stop. Nothing here reads a clock.
    """

    states: int
    actions: int
    horizon: int
    budget: float
    seconds_per_work: float = SECONDS_PER_WORK
    counts: list[int] = field(default_factory=lambda: [1])  # epoch 0: one zero vector
    peak_seconds: float = 0.0  # the largest forecast so far: what the decision rests on
    final: bool = False  # the last epoch came: the solver stops by its own rule

    @classmethod
    def of(cls, model: AteModel, budget: float) -> ExactForecast:
        """The forecast of one model's exact solve within ``budget`` seconds."""
        return cls(model.pomdp.n_states, len(model.pomdp.actions), model.horizon, budget)

    def add(self, vectors: int, final: bool = False) -> None:
        """Take in the vector count of the next finished epoch (``final``: the run stops
        after it by its own rule)."""
        self.counts.append(int(vectors))
        self.final = final
        self.peak_seconds = max(self.peak_seconds, self.predicted_seconds)

    @property
    def epochs(self) -> int:
        """The epochs finished so far."""
        return len(self.counts) - 1

    @property
    def spent_work(self) -> float:
        """Counted work of the epochs finished so far."""
        return sum(epoch_work(self.states, self.actions, n) for n in self.counts[1:])

    @property
    def remaining_work(self) -> float:
        """Forecast work of the epochs still to run (none after the last)."""
        if self.epochs == 0 or self.final:
            return 0.0
        growth = math.log(max(1.0, self.counts[-1] / max(1, self.counts[-2])))
        vectors, work = float(self.counts[-1]), 0.0
        for _ in range(self.epochs, self.horizon):
            growth *= GROWTH_DECAY
            vectors *= math.exp(growth)
            work += epoch_work(self.states, self.actions, round(vectors))
        return work

    @property
    def predicted_seconds(self) -> float:
        """The whole solve's forecast cost in seconds: work done plus work to come."""
        return (self.spent_work + self.remaining_work) * self.seconds_per_work

    @property
    def overruns(self) -> bool:
        """Whether epochs remain and the forecast exceeds the budget."""
        remain = self.epochs < self.horizon and not self.final
        return remain and self.predicted_seconds > self.budget

    @property
    def verdict(self) -> str:
        """The rule's reading of the forecast, in a line."""
        if self.overruns:
            return (
                f"forecast {self.predicted_seconds:.1f} s > {self.budget:g} s "
                f"after epoch {self.epochs}"
            )
        return f"forecast at most {self.peak_seconds:.1f} s <= {self.budget:g} s"

    def watch(self, stat: EpochStat) -> None:
        """A solver progress callback: stops the run (`SolveStopped`) once it overruns."""
        self.add(stat.vectors, final=stat.error == 0.0)
        if self.overruns:
            raise SolveStopped(f"exact solve stopped: {self.verdict}")

    def outcome(self, seconds: float) -> ExactOutcome:
        """The rule's outcome after an exact attempt of ``seconds`` that ended as the
        forecast says (stopped when it overruns, else finished)."""
        decision = "grid" if self.overruns else "exact"
        return ExactOutcome(decision, self.peak_seconds, self.epochs, seconds, False, self.verdict)


@dataclass(frozen=True)
class ExactOutcome:
    """What became of a model's exact solve under the forecast rule.

    ``decision`` is ``exact`` (the forecast stayed within the budget and the run finished)
    or ``grid``; ``predicted`` the largest forecast of the whole exact solve's cost in
    seconds while it ran (above the budget for a stopped run; NaN: not tried); ``epochs``
    the exact epochs that finished; ``seconds`` the exact attempt's wall time (NaN: not
    tried); ``miss`` whether a run forecast to fit did not finish (the guard or a solver
    failure stopped it); ``reason`` a line saying why.
    """

    decision: str
    predicted: float
    epochs: int
    seconds: float
    miss: bool
    reason: str

    def row(self) -> dict[str, object]:
        """The solver table's columns of the rule."""
        return dict(
            decision=self.decision,
            predicted=round(self.predicted, 3) if math.isfinite(self.predicted) else self.predicted,
            exact_epochs=self.epochs,
            exact_seconds=round(self.seconds, 3) if math.isfinite(self.seconds) else self.seconds,
            miss=self.miss,
            reason=self.reason,
        )


#: the solver table's columns of the rule (`ExactOutcome.row`)
OUTCOME_COLUMNS = ("decision", "predicted", "exact_epochs", "exact_seconds", "miss", "reason")


@dataclass(frozen=True)
class Planned:
    """What `Planner.plan` made of one model: the solution, the method that gave it, what
    became of the exact attempt, and the time taken."""

    solution: Solution
    method: str
    outcome: ExactOutcome
    seconds: float


@dataclass(frozen=True)
class KnownSolution:
    """Where a planner's solve of one model is kept: the method, the digest of the model's
    content (`content_digest`), the solver binary's identity and the solution cache entry."""

    method: str
    digest: str
    binary: str
    key: str


@dataclass(frozen=True)
class Planner:
    """Exact incprune while its forecast fits a budget per model, else the grid: the
    experiment's rule.

    ``methods`` remembers the method chosen per model (by `AteModel.name`), so a later solve
    of the same model (a simulation worker's) asks for exactly the solve made before and
    finds it in the cache. ``solutions`` remembers where in the cache each solve went
    (`locate`), so that a worker's `solve` reads it straight from there instead of
    deriving the key again (the model's text, its run-time beliefs, their hashes).
    Picklable (two dicts and two numbers), so the workers carry it.
    """

    methods: dict[str, str] = field(default_factory=dict)
    budget: float = EXACT_BUDGET_SECONDS
    binary: str | None = None
    solutions: dict[str, KnownSolution] = field(default_factory=dict)

    @property
    def fingerprint(self) -> str:
        """Equal for planners that make the same solves (the methods, budget, rule and
        binary)."""
        methods = ",".join(f"{k}={v}" for k, v in sorted(self.methods.items()))
        return f"{self.rule}|{self.binary}|{methods}"

    @property
    def rule(self) -> str:
        """What the decisions depend on besides the model: the budget and the constants."""
        constants = (
            SECONDS_PER_WORK,
            GROWTH_DECAY,
            GUARD_FACTOR,
            GUARD_MIN_SECONDS,
            FULL_EXACT_BUDGET_SECONDS,
            FULL_EXACT_MAX_STATES,
        )
        return "|".join(str(c) for c in (self.budget, *constants))

    def exact_budget(self, model: AteModel) -> float | None:
        """Seconds of exact incprune for a model; None: straight to the grid method.

        Full models get the smaller `FULL_EXACT_BUDGET_SECONDS` (never more than the
        budget), and only up to `FULL_EXACT_MAX_STATES` states (the one-task S models):
        on every layout's larger full models the vector counts grow by a factor of
        hundreds an epoch (`scripts/calibrate_planning.py`), so the forecast would stop
        them after an epoch or two anyway.
        """
        if not model.full:
            return self.budget
        if model.pomdp.n_states > FULL_EXACT_MAX_STATES:
            return None
        return min(self.budget, FULL_EXACT_BUDGET_SECONDS)

    def options(self, model: AteModel, method: str) -> PomdpSolve:
        """The solver of one model by one method (the cache key does not depend on the
        guard's time limit)."""
        limit = None
        if method == "incprune":
            limit = guard_seconds(self.exact_budget(model) or self.budget)
        return solver_options(model, method, binary=self.binary, time_limit=limit)

    def run(
        self,
        model: AteModel,
        method: str | None = None,
        keep_time_limited: bool = True,
        progress: Callable[[EpochStat], None] | None = None,
    ) -> Solution:
        """Solve (or fetch) one model with its chosen method (incprune unless told, or
        grid for a model whose exact budget is none); ``keep_time_limited=False`` raises
        `SolverTimeLimit` for an exact attempt stopped by the guard."""
        default = "incprune" if self.exact_budget(model) is not None else "grid"
        chosen = method or self.methods.get(model.name, default)
        solver = self.options(model, chosen)
        return solver.solve(model.pomdp, progress=progress, keep_time_limited=keep_time_limited)

    def solve(self, model: AteModel) -> AlphaVectorPolicy:
        """A policy bank's `solve(model) -> policy`: read from the cache entry noted in
        `solutions`, when it is this model's, else solved (or fetched) by `run`."""
        policy = self._known_policy(model)
        return policy if policy is not None else self.run(model).policy

    def locate(self, model: AteModel, method: str, solution: Solution) -> KnownSolution | None:
        """Where the cache keeps ``solution``, this planner's solve of ``model`` by
        ``method`` (for `solutions`); None when it is not in the cache."""
        if solution.cache_key is None:
            return None
        binary = binary_identity(find_binary(self.binary))
        return KnownSolution(method, content_digest(model.pomdp), binary, solution.cache_key)

    def _known_policy(self, model: AteModel) -> AlphaVectorPolicy | None:
        """The policy of the cache entry noted for ``model``; None when none is noted for
        this method, model content and binary, or the entry is gone or does not read (the
        caller then takes the way that warns and solves again)."""
        known = self.solutions.get(model.name)
        default = "incprune" if self.exact_budget(model) is not None else "grid"
        if known is None or known.method != self.methods.get(model.name, default):
            return None
        if known.digest != content_digest(model.pomdp):
            return None
        if known.binary != binary_identity(find_binary(self.binary)):
            return None
        entry = SolutionCache().peek(known.key)
        if entry is None or "alpha" not in entry.files:
            return None
        try:
            alpha = parse_alpha(entry.files["alpha"])
        except SolverFileError:
            return None
        if alpha.n_states != model.pomdp.n_states:
            return None
        return AlphaVectorPolicy.from_alpha(alpha, list(model.pomdp.actions))

    def attempt(self, model: AteModel) -> tuple[Solution | None, ExactOutcome]:
        """Run exact incprune on one model under the forecast rule: its solution when the
        rule let it finish, and what became of it."""
        budget = self.exact_budget(model)
        if budget is None:
            reason = f"not tried (> {FULL_EXACT_MAX_STATES} states)"
            return None, ExactOutcome("grid", math.nan, 0, math.nan, False, reason)
        forecast = ExactForecast.of(model, budget)
        began = time.perf_counter()
        try:
            solution = self.run(model, "incprune", keep_time_limited=False, progress=forecast.watch)
        except SolveStopped:
            return None, forecast.outcome(time.perf_counter() - began)
        except SolverError as exc:  # the guard's time limit, or e.g. the memory limit
            # the reason names no wall time (`exact_seconds` has it), so that identical runs
            # that miss alike write the same line
            if isinstance(exc, SolverTimeLimit):
                limit = guard_seconds(budget)
                reason = f"forecast to fit, stopped by the guard's {limit:g} s time limit"
            else:
                reason = f"forecast to fit, stopped by a failure: {str(exc).splitlines()[0]}"
            seconds = time.perf_counter() - began
            return None, ExactOutcome(
                "grid", forecast.peak_seconds, forecast.epochs, seconds, True, reason
            )
        if solution.cached:  # the same rule, replayed on the epochs the cache kept
            forecast = ExactForecast.of(model, budget)
            for stat in solution.epochs:
                forecast.add(stat.vectors, final=stat.error == 0.0)
                if forecast.overruns:
                    return None, forecast.outcome(solution.wall_time)
        return solution, forecast.outcome(solution.wall_time)

    def plan(self, model: AteModel, known: ExactOutcome | None = None) -> Planned:
        """Exact incprune while its forecast fits the model's budget, else the grid method.

        ``known`` is the outcome remembered from an earlier run of the same model, rule
        and binary: a model the rule sent to the grid is not tried again.
        """
        began = time.perf_counter()
        solution: Solution | None = None
        if known is not None and known.decision == "grid":
            outcome = known
        else:
            solution, outcome = self.attempt(model)
        method = "incprune" if solution is not None else "grid"
        if solution is None:
            solution = self.run(model, "grid")
        seconds = solution.wall_time if solution.cached else time.perf_counter() - began
        return Planned(solution, method, outcome, float(seconds))
