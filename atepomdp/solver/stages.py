"""Time-dependent episodes: a sequence of models, each for a number of steps, solved as one.

An episode whose dynamics, rewards or discount change over time (a morning shift then an
afternoon one, a task that changes after its first phase) is a list of `Stage`s: stage k
runs ``model`` for ``horizon`` steps, then stage k+1 takes over in the same states. The
stages are solved last first, each with the next stage's value function as its terminal
values (pomdp-solve's ``-terminal_values``), so the first stage's value is the whole
episode's and every step has its own optimal value function (`StagedSolution.policy_at`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from atepomdp.errors import SolverError
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.policy import AlphaVectorPolicy, AlphaVectors
from atepomdp.solver.pomdpsolve import PomdpSolve, Solution


@dataclass(frozen=True)
class Stage:
    """One part of an episode: ``model`` for ``horizon`` steps."""

    model: TabularPOMDP
    horizon: int


@dataclass(frozen=True)
class StagedSolution:
    """The stages' solutions, first stage first; step t of the episode (0-based) acts by
    the value function with the steps left in its stage, the later stages included."""

    stages: tuple[Stage, ...]
    solutions: tuple[Solution, ...]

    @property
    def horizon(self) -> int:
        """The episode's steps: the stages' horizons added up."""
        return sum(stage.horizon for stage in self.stages)

    def stage_of(self, t: int) -> tuple[int, int]:
        """The stage step ``t`` falls in and the steps left in that stage (at least 1)."""
        if not 0 <= t < self.horizon:
            raise SolverError(f"step {t} is outside the episode's {self.horizon} steps")
        for k, stage in enumerate(self.stages):
            if t < stage.horizon:
                return k, stage.horizon - t
            t -= stage.horizon
        raise AssertionError("unreachable: t was checked against the horizon")

    def model_at(self, t: int) -> TabularPOMDP:
        """The model that governs step ``t``."""
        return self.stages[self.stage_of(t)[0]].model

    def policy_at(self, t: int) -> AlphaVectorPolicy:
        """The optimal policy of step ``t``: its stage's value function with the stage's
        steps left (a run that stopped changing early keeps its last set)."""
        k, left = self.stage_of(t)
        solution = self.solutions[k]
        if not solution.epoch_alphas:  # one epoch only, or a run that kept no epochs
            return solution.policy
        epoch = solution.epoch_alphas[min(left, len(solution.epoch_alphas)) - 1]
        names = self.stages[k].model.actions
        return AlphaVectorPolicy(epoch.vectors, epoch.actions, names)

    def action(self, b: np.ndarray, t: int) -> int:
        """The optimal action index at belief ``b`` in step ``t``."""
        return int(self.policy_at(t).action(b))

    def value(self, b: np.ndarray) -> float | np.ndarray:
        """The whole episode's optimal value at the start belief(s) ``b``."""
        return self.solutions[0].policy.value(b)


def solve_stages(
    stages: Sequence[Stage | tuple[TabularPOMDP, int]],
    method: str = "incprune",
    terminal_values: AlphaVectors | np.ndarray | None = None,
    **options: Any,
) -> StagedSolution:
    """Solve the stages of a time-dependent episode, chained through terminal values.

    Args:
        stages: `Stage`s or (model, horizon) pairs, in the episode's order; every model has
            the same states (by name, in the same order).
        method: the pomdp-solve method for every stage.
        terminal_values: the values after the last stage (default zero).
        **options: `PomdpSolve`'s other options (binary, cache, epsilon, ...), for every
            stage; ``horizon`` and ``terminal_values`` are the stages' own.

    Returns:
        The `StagedSolution`: one `Solution` per stage and the policy of every step.
    """
    chain = tuple(s if isinstance(s, Stage) else Stage(*s) for s in stages)
    _check_stages(chain)
    for reserved in ("horizon", "controller", "save_all"):
        if reserved in options:
            raise SolverError(f"solve_stages sets {reserved!r} itself; it cannot be given")
    solutions: list[Solution] = []
    after: AlphaVectors | np.ndarray | None = terminal_values
    for stage in reversed(chain):
        solver = PomdpSolve(
            method,
            horizon=stage.horizon,
            controller=False,
            save_all=True,
            terminal_values=after,
            **options,
        )
        solution = solver.solve(stage.model)
        solutions.append(solution)
        after = solution.alpha
    return StagedSolution(chain, tuple(reversed(solutions)))


def _check_stages(chain: tuple[Stage, ...]) -> None:
    """The stages must be models over one state space, each with a horizon of 1 or more."""
    if not chain:
        raise SolverError("an episode needs at least one stage")
    states = chain[0].model.states
    for k, stage in enumerate(chain):
        if not isinstance(stage.model, TabularPOMDP):
            raise SolverError(f"stage {k}: the model is a {type(stage.model).__name__}")
        horizon = stage.horizon
        if isinstance(horizon, bool) or not isinstance(horizon, int) or horizon < 1:
            raise SolverError(
                f"stage {k}: the horizon must be a whole number >= 1, not {horizon!r}"
            )
        if stage.model.states != states:
            raise SolverError(
                f"stage {k}: its states differ from the first stage's "
                f"({stage.model.n_states} against {len(states)}); the stages of one "
                "episode share their states"
            )
