"""Dissertation Appendix B on the Two-Starts layout: one start-agnostic ATE-POMDP against
one model per start, over all 8 (start, task) intentions.

The start-agnostic model holds the trajectories of both starts H1 and H2 with one
indicating action per task (`build_full_ate_model` over the starts); the per-start models
are the ordinary D models of H1 and H2. For each intention the person walks the learned
trajectory from its start; the robot starts from b_partial(0) of its model (for the
start-agnostic one: the k = 0 states of both starts), follows the solved D policy, and
after each `wait` updates its belief with the person's move. The outcome is the task it
indicates and the number of waits before it (the time to indication). The per-start
column uses the model of the true start (the dissertation's trial-and-error choice, made
right); a third column is the start-agnostic model with location observations (move,
cell), Appendix B's alternative. The models use the ±100 rewards (`WAGERING`): Appendix B's
robot indicates a task even when two trajectories cannot be told apart ("one correct and
one incorrect intention inferred"), which the chapter 4 robots, certain before they act,
never do.

Models are solved by the grid (search) method seeded with their run-time beliefs (b_full
and every b_partial(k)) through the solution cache by default; exact incprune does not
finish on the 49-state start-agnostic model in minutes.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from atepomdp import layouts
from atepomdp.ate.beliefs import b_partial, seeds
from atepomdp.ate.build import build_ate_model, build_full_ate_model
from atepomdp.ate.model import WAGERING, AteModel
from atepomdp.ate.planning import Cache, exact_solver, grid_solver
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import ExperimentError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.policy import AlphaVectorPolicy

LAYOUT = "two-starts"
COLUMNS: tuple[tuple[str, str], ...] = (
    ("agnostic", "start-agnostic model"),
    ("per_start", "model per start"),
    ("located", "start-agnostic, location obs."),
)


@dataclass(frozen=True)
class Outcome:
    """What the robot indicated (None: nothing before the trajectory ended) and when."""

    indicated: str | None
    waits: int

    def correct(self, task: str) -> bool:
        """Whether the robot indicated the person's true task."""
        return self.indicated == task


@dataclass(frozen=True)
class Intention:
    """One (start, task) the person can have, its moves, and each model's outcome."""

    start: str
    task: str
    moves: tuple[str, ...]
    outcomes: dict[str, Outcome]


@dataclass
class AppendixB:
    """The 8 intentions' outcomes with the models' sizes and solve times (s)."""

    intentions: list[Intention]
    method: str
    states: dict[str, str] = field(default_factory=dict)
    seconds: dict[str, str] = field(default_factory=dict)

    def correct(self, column: str) -> int:
        """How many intentions a column indicated correctly."""
        return sum(i.outcomes[column].correct(i.task) for i in self.intentions)

    def mean_waits(self, column: str) -> float:
        """The column's mean time to indication (waits before indicating)."""
        return float(np.mean([i.outcomes[column].waits for i in self.intentions]))

    def twins(self) -> list[tuple[Intention, Intention]]:
        """Pairs of intentions from different starts whose move sequences are equal: a
        model that sees moves alone gets the same observations from both."""
        pairs = []
        for i, a in enumerate(self.intentions):
            for b in self.intentions[i + 1 :]:
                if a.start != b.start and a.moves == b.moves:
                    pairs.append((a, b))
        return pairs

    def explanation(self) -> str:
        """Why the start-agnostic model gets at most 8 − (number of twins) right."""
        twins = self.twins()
        named = "; ".join(
            f"{a.start} → {a.task} and {b.start} → {b.task} ({' '.join(a.moves)})" for a, b in twins
        )
        n = len(self.intentions)
        agnostic, per_start = self.correct("agnostic"), self.correct("per_start")
        located = self.correct("located")
        return (
            f"Observations are the person's moves only, so the start-agnostic model "
            f"cannot tell apart {len(twins)} pair(s) of intentions: {named or 'none'}. "
            "Both intentions of a pair give the same observation at every step, so the "
            "robot's belief and its indication are the same for both and at most one of "
            f"each pair is right: at most {n - len(twins)}/{n} (the dissertation's 6/8; "
            f"here {agnostic}/{n}). One model per start knows where the person began and "
            f"separates the pairs ({per_start}/{n}, the dissertation's 8/8), and so does the "
            "single model when each observation also names the cell the person then "
            f"stands in ({located}/{n}): the two trajectories of a pair walk through "
            "different cells."
        )

    def markdown(self) -> list[str]:
        """The table: one row per intention, then totals, sizes and solve times."""
        head = " | ".join(label for _, label in COLUMNS)
        lines = [
            "Cells: the task indicated, ✓/✗, (time to indication: waits before it). D "
            f"models, solved with {self.method} at horizon longest trajectory + 2.",
            "",
            f"| start | task | trajectory | {head} |",
            "|---|---|---|" + "---|" * len(COLUMNS),
        ]
        for i in self.intentions:
            cells = " | ".join(_cell(i.outcomes[c], i.task) for c, _ in COLUMNS)
            lines.append(f"| {i.start} | {i.task} | {' '.join(i.moves)} | {cells} |")
        n = len(self.intentions)
        totals = " | ".join(
            f"**{self.correct(c)}/{n}**, mean {self.mean_waits(c):.2f} waits" for c, _ in COLUMNS
        )
        lines.append(f"| **correct** | | | {totals} |")
        lines.append(f"| size | | | {' | '.join(self.states[c] for c, _ in COLUMNS)} |")
        lines.append(f"| solve time | | | {' | '.join(self.seconds[c] for c, _ in COLUMNS)} |")
        return lines


def _cell(outcome: Outcome, task: str) -> str:
    """One table cell: the indicated task, right or wrong, and the waits before it."""
    if outcome.indicated is None:
        return f"none ✗ ({outcome.waits})"
    return f"{outcome.indicated} {'✓' if outcome.correct(task) else '✗'} ({outcome.waits})"


def solve(
    model: AteModel,
    beliefs: Sequence[np.ndarray],
    method: str = "grid",
    time_limit: float = 60.0,
    cache: Cache = True,
) -> tuple[AlphaVectorPolicy, float]:
    """The model's alpha-vector policy and its solve's wall time (s; the first solve's
    when it comes from the cache): the grid (search) seeded with ``beliefs``, or exact
    incprune. ExperimentError when incprune does not finish."""
    if method == "grid":
        solver = grid_solver(model, beliefs, cache=cache, fg_type="search")
    else:
        solver = exact_solver(model, cache=cache, time_limit=time_limit)
    started = time.perf_counter()
    solution = solver.solve(model.pomdp)
    if solution.time_limited:
        raise ExperimentError(
            f"Appendix B: {method} did not finish in {time_limit:g} s on a "
            f"{model.pomdp.n_states}-state model; use the grid method"
        )
    seconds = solution.wall_time if solution.cached else time.perf_counter() - started
    return solution.policy, float(seconds)


def run(model: AteModel, policy: AlphaVectorPolicy, belief: np.ndarray, state: int) -> Outcome:
    """Step the robot's policy against the person's true trajectory from ``state``."""
    p = model.pomdp
    updater = DiscreteUpdater(p)
    waits = 0
    for _ in range(model.horizon + 1):
        action = int(policy.action(belief))
        if action != model.WAIT:
            return Outcome(model.task_of(action), waits)
        if state == model.terminal:
            break
        state = int(np.argmax(p.T[model.WAIT, state]))
        z = int(np.argmax(p.O[model.WAIT, state]))
        belief = updater.update(belief, model.WAIT, z)
        waits += 1
    return Outcome(None, waits)


def _size(models: Sequence[AteModel]) -> str:
    """States (summed over a set of models) and observations of a column's models."""
    states = " + ".join(str(m.pomdp.n_states) for m in models)
    return f"{states} states, {models[0].pomdp.n_observations} obs."


def appendix_b(method: str = "grid", time_limit: float = 60.0, cache: Cache = True) -> AppendixB:
    """Build, solve and step every (start, task) intention of the Two-Starts layout."""
    layout = layouts.load(LAYOUT)
    behaviours = learn_behaviours(layout)
    starts = layout.start_names
    agnostic = build_full_ate_model(behaviours, "D", rewards=WAGERING, perspectives=starts)
    located = build_full_ate_model(
        behaviours, "D", rewards=WAGERING, perspectives=starts, location_observations=True
    )
    per_start = {s: build_ate_model(behaviours, s, "D", rewards=WAGERING) for s in starts}

    policies, times = {}, {}
    for key, model in (("agnostic", agnostic), ("located", located)):
        policies[key], times[key] = solve(model, seeds(model), method, time_limit, cache)
    for s, model in per_start.items():
        policies[s], times[s] = solve(model, seeds(model), method, time_limit, cache)

    intentions = []
    for s in starts:
        own = per_start[s]
        for task in layout.tasks:
            outcomes = {
                "agnostic": run(
                    agnostic,
                    policies["agnostic"],
                    b_partial(agnostic, 0),
                    agnostic.state(task, 0, s),
                ),
                "per_start": run(own, policies[s], b_partial(own, 0), own.state(task, 0)),
                "located": run(
                    located, policies["located"], b_partial(located, 0), located.state(task, 0, s)
                ),
            }
            moves = tuple(behaviours.of(s, task).labels)
            intentions.append(Intention(s, task, moves, outcomes))
    return AppendixB(
        intentions=intentions,
        method=method,
        states={
            "agnostic": _size([agnostic]),
            "per_start": _size(list(per_start.values())),
            "located": _size([located]),
        },
        seconds={
            "agnostic": f"{times['agnostic']:.2f} s",
            "per_start": " + ".join(f"{times[s]:.2f}" for s in starts) + " s",
            "located": f"{times['located']:.2f} s",
        },
    )
