"""The solved per-perspective ATE-POMDP policies the robots think with: built, solved once, reused.

D: one model per perspective, holding the trajectories to every other object (the robot
restricts its initial belief to the tasks still available, so one solved model serves every
situation). S: one model per (perspective, remaining tasks), built on demand. Each model is
solved with the vendored pomdp-solve, exact incremental pruning with horizon = longest
trajectory + 2, through the on-disk `SolutionCache` (solve once, reuse in every later run),
and kept in memory for the rest of the process.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from atepomdp.ate import AteModel, AteRewards, build_ate_model
from atepomdp.behaviours import Behaviours
from atepomdp.policy import AlphaVectorPolicy
from atepomdp.solver.pomdpsolve import PomdpSolve

Solve = Callable[[AteModel], AlphaVectorPolicy]


def incprune(cache: object = True, binary: str | None = None) -> Solve:
    """Exact incremental pruning at the model's horizon, through the solution cache."""

    def solve(model: AteModel) -> AlphaVectorPolicy:
        """Run (or fetch from the cache) one exact solve."""
        solver = PomdpSolve(method="incprune", horizon=model.horizon, binary=binary, cache=cache)
        return solver.solve(model.pomdp).policy

    return solve


class AtePolicies:
    """A bank of solved ATE-POMDPs of one layout and variant: ``get(perspective, tasks)``."""

    def __init__(
        self,
        behaviours: Behaviours,
        variant: str = "D",
        solve: Solve | None = None,
        rewards: AteRewards | None = None,
        preference: Iterable[str] | None = None,
    ) -> None:
        self.behaviours = behaviours
        self.variant = variant
        self.solve = solve or incprune()
        self.rewards = rewards
        self.preference = tuple(preference) if preference is not None else None
        self._solved: dict[
            tuple[str, tuple[str, ...] | None], tuple[AteModel, AlphaVectorPolicy]
        ] = {}

    def key(self, perspective: str, tasks: Iterable[str] | None = None) -> tuple:
        """D models are keyed by perspective alone, S models also by the remaining tasks."""
        if self.variant == "D" or tasks is None:
            return (perspective, None)
        return (perspective, tuple(sorted(set(tasks))))

    def get(
        self, perspective: str, tasks: Iterable[str] | None = None
    ) -> tuple[AteModel, AlphaVectorPolicy]:
        """The model and its solved policy (built and solved on first use)."""
        key = self.key(perspective, tasks)
        found = self._solved.get(key)
        if found is None:
            model = build_ate_model(
                self.behaviours,
                perspective,
                self.variant,
                tasks=key[1],
                rewards=self.rewards,
                preference=self.preference,
            )
            found = (model, self.solve(model))
            self._solved[key] = found
        return found

    def __len__(self) -> int:
        """How many models have been solved (or fetched) so far."""
        return len(self._solved)
