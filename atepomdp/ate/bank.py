"""The solved ATE-POMDPs a robot thinks with: each built and solved once, then kept.

`AtePolicies` holds the dissertation's models: D one per perspective, holding the
trajectories to every other object (the robot restricts its initial belief to the tasks
still available, so one solved model serves every situation); S one per (perspective,
remaining tasks), built on demand. `FullAtePolicies` holds full models: D one of every
perspective and task for the whole episode; S one per remaining-task set (its
``assist_X`` reward cannot tell a completed object from a free one, so the set must be the
model's). Both take ``location_observations`` (their models then observe (move, cell));
the on-disk cache keys on the file's content, so those solutions never mix with the
others. `RobustAtePolicies` holds the robust models of a person's paths, pauses and noisy
sensor. `bank_name` / `bank_for` name and make a bank: ``D``, ``S-full``, ``D-loc``.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from typing import Any

from atepomdp.ate.build import (
    PathDistribution,
    build_ate_model,
    build_full_ate_model,
    robust_ate_model,
)
from atepomdp.ate.model import VARIANTS, AteModel, AteRewards
from atepomdp.ate.planning import Solve, grid, solver_for
from atepomdp.behaviours import Behaviours
from atepomdp.errors import AteError
from atepomdp.pomdp.policy import AlphaVectorPolicy


class _Bank:
    """What both banks share: the layout's behaviours, the variant, the model options and
    the solve function, and the memo that builds and solves each model once."""

    def __init__(
        self,
        behaviours: Behaviours,
        variant: str = "D",
        solve: Solve | None = None,
        rewards: AteRewards | None = None,
        preference: Iterable[str] | None = None,
        location_observations: bool = False,
    ) -> None:
        self.behaviours = behaviours
        self.variant = variant
        self.solve = solve or self._default_solve()
        self.rewards = rewards
        self.preference = tuple(preference) if preference is not None else None
        self.location_observations = location_observations
        self._solved: dict[Hashable, tuple[AteModel, AlphaVectorPolicy]] = {}

    @staticmethod
    def _default_solve() -> Solve:
        """The solve function used when none is given."""
        return solver_for("auto")

    def _memo(
        self, key: Hashable, build: Callable[..., AteModel], **where: Any
    ) -> tuple[AteModel, AlphaVectorPolicy]:
        """The model ``build(behaviours, **where)`` (with the bank's variant and options)
        and its solved policy, kept under ``key``: built and solved on first use."""
        found = self._solved.get(key)
        if found is None:
            model = build(
                self.behaviours,
                variant=self.variant,
                rewards=self.rewards,
                preference=self.preference,
                location_observations=self.location_observations,
                **where,
            )
            found = (model, self.solve(model))
            self._solved[key] = found
        return found

    def __len__(self) -> int:
        """How many models have been solved (or fetched) so far."""
        return len(self._solved)


def _task_key(variant: str, tasks: Iterable[str] | None) -> tuple[str, ...] | None:
    """How a bank keys a model's tasks: None (every task) for D or when none are given,
    else S's remaining set, sorted and each once."""
    return None if variant == "D" or tasks is None else tuple(sorted(set(tasks)))


class AtePolicies(_Bank):
    """The dissertation's models of one layout and variant: ``get(perspective, tasks)``."""

    def key(
        self, perspective: str, tasks: Iterable[str] | None = None
    ) -> tuple[str, tuple[str, ...] | None]:
        """D models are keyed by perspective alone, S models also by the remaining tasks."""
        return (perspective, _task_key(self.variant, tasks))

    def get(
        self, perspective: str, tasks: Iterable[str] | None = None
    ) -> tuple[AteModel, AlphaVectorPolicy]:
        """The model and its solved policy (built and solved on first use)."""
        key = self.key(perspective, tasks)
        return self._memo(key, build_ate_model, perspective=perspective, tasks=key[1])


class FullAtePolicies(_Bank):
    """Full models of one layout and variant: ``get(tasks)``.

    D: one model of every perspective and task (``tasks`` is ignored); S: one model of
    every perspective per remaining-task set. Solved with ``solve`` (default grid: exact
    incprune does not finish on full models) through the same cache as `AtePolicies`.
    """

    @staticmethod
    def _default_solve() -> Solve:
        """Grid: exact incprune does not finish on full models."""
        return grid()

    def key(self, tasks: Iterable[str] | None = None) -> tuple[str, ...] | None:
        """D's one model is keyed None, S's by the remaining tasks."""
        return _task_key(self.variant, tasks)

    def get(self, tasks: Iterable[str] | None = None) -> tuple[AteModel, AlphaVectorPolicy]:
        """The full model (of ``tasks`` for S) and its solved policy, solved on first use."""
        key = self.key(tasks)
        return self._memo(key, build_full_ate_model, tasks=key)


class RobustAtePolicies(AtePolicies):
    """The robust models of one layout and variant (`build.robust_ate_model`): the
    person's paths with their probabilities, pauses and a noisy sensor; keyed as
    `AtePolicies`. With one path per task and neither pauses nor noise they are the
    dissertation's models."""

    def __init__(
        self,
        behaviours: Behaviours,
        variant: str = "D",
        solve: Solve | None = None,
        paths: PathDistribution | None = None,
        pause: float = 0.0,
        noise: float = 0.0,
    ) -> None:
        super().__init__(behaviours, variant, solve=solve)
        self.paths = paths or {(t.perspective, t.task): [(t.moves, 1.0)] for t in behaviours}
        self.pause = pause
        self.noise = noise

    def get(
        self, perspective: str, tasks: Iterable[str] | None = None
    ) -> tuple[AteModel, AlphaVectorPolicy]:
        """The robust model and its solved policy (built and solved on first use)."""
        key = self.key(perspective, tasks)
        found = self._solved.get(key)
        if found is None:
            model = robust_ate_model(
                self.behaviours.layout,
                self.paths,
                perspective,
                self.variant,
                tasks=key[1],
                pause=self.pause,
                noise=self.noise,
            )
            found = (model, self.solve(model))
            self._solved[key] = found
        return found


def bank_name(variant: str, full: bool, location_observations: bool) -> str:
    """The name of a bank: ``D``, ``S-full``, ``D-loc``, ``S-full-loc`` (variant, then
    full, then location observations)."""
    return variant + ("-full" if full else "") + ("-loc" if location_observations else "")


def bank_for(
    behaviours: Behaviours,
    name: str,
    solve: Solve | None = None,
    rewards: AteRewards | None = None,
    preference: Iterable[str] | None = None,
) -> AtePolicies | FullAtePolicies:
    """The bank a name (`bank_name`) stands for: ``D`` / ``S`` an `AtePolicies`, ``-full``
    a `FullAtePolicies`, ``-loc`` with location observations."""
    variant, *flags = name.split("-")
    if variant not in VARIANTS or any(f not in ("full", "loc") for f in flags):
        raise AteError(f"unknown policy bank {name!r} (e.g. D, S-full, D-loc, S-full-loc)")
    cls = FullAtePolicies if "full" in flags else AtePolicies
    return cls(
        behaviours,
        variant,
        solve=solve,
        rewards=rewards,
        preference=preference,
        location_observations="loc" in flags,
    )


def banks_on_demand(
    behaviours: Behaviours, solve: Solve | None = None
) -> Callable[[str], AtePolicies | FullAtePolicies]:
    """One layout's banks by name (`bank_for`), each made on first use and then shared:
    what a simulation's ``policies`` takes."""
    banks: dict[str, AtePolicies | FullAtePolicies] = {}

    def policies(name: str) -> AtePolicies | FullAtePolicies:
        """The bank of that name, made on first use."""
        if name not in banks:
            banks[name] = bank_for(behaviours, name, solve=solve)
        return banks[name]

    return policies
