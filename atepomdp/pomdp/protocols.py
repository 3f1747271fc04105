"""The contracts that pass between the toolkit's parts, as typing Protocols.

A `Policy` maps a belief to an action (`AlphaVectorPolicy`, or a fixed rule of a test or
a command); an `Updater` turns a belief, an action and an observation into the next
belief (`DiscreteUpdater`): POMDPs.jl's `action(policy, b)` and `update(updater, b, a,
o)`. A `PolicyBank` hands out solved models on demand (the robots' banks).
"""

from __future__ import annotations

from typing import Any, Protocol, SupportsInt, TypeVar

import numpy as np


class Policy(Protocol):
    """Anything that picks an action index at a belief."""

    def action(self, b: np.ndarray) -> SupportsInt:
        """The action index to take at belief ``b`` (an int, or a numpy integer)."""
        ...


class Updater(Protocol):
    """Anything that updates a belief after an action and an observation."""

    def update(self, b: np.ndarray, a: int | str, z: int | str) -> np.ndarray:
        """The belief after doing ``a`` at ``b`` and seeing ``z``."""
        ...


ModelT_co = TypeVar("ModelT_co", covariant=True)


class PolicyBank(Protocol[ModelT_co]):
    """Solved models on demand: ``get(key...)`` returns a model and its policy, each built
    and solved once; the key is the bank's own (a perspective, a set of tasks, ...)."""

    @property
    def variant(self) -> str:
        """What kind of models the bank holds (for ATE-POMDPs: D or S)."""
        ...

    def get(self, *key: Any, **named: Any) -> tuple[ModelT_co, Policy]:
        """The model for ``key`` and its solved policy."""
        ...
