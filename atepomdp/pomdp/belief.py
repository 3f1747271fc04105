"""Beliefs over a discrete POMDP: the Bayes update (eq. 2.18/2.19).

``DiscreteUpdater(pomdp).update(b, a, z)`` computes
``b'(s') ∝ O[a, s', z] · Σ_s T[a, s, s'] b(s)``. An observation that has probability 0
under ``b`` and ``a`` is not turned into NaNs or a zero vector: the update raises
``ImpossibleObservation`` (carrying the action, the observation and the belief), and the
caller decides what it means (usually: the world is not what the model assumes).
"""

from __future__ import annotations

import numpy as np

from atepomdp.errors import BeliefError, ImpossibleObservation
from atepomdp.pomdp.model import TabularPOMDP

#: An observation whose probability is at most this is treated as impossible.
IMPOSSIBLE_BELOW = 1e-12


def _index(names: list[str], item: int | str, kind: str) -> int:
    """An action/observation given by index or by name, as an index."""
    if isinstance(item, str):
        try:
            return names.index(item)
        except ValueError:
            raise BeliefError(f"no {kind} named {item!r} (known: {', '.join(names)})") from None
    index = int(item)
    if not 0 <= index < len(names):
        raise BeliefError(f"{kind} index {index} is out of range 0..{len(names) - 1}")
    return index


class DiscreteUpdater:
    """The exact Bayes filter of a tabular POMDP (POMDPs.jl's ``DiscreteUpdater``)."""

    def __init__(self, pomdp: TabularPOMDP) -> None:
        self.pomdp = pomdp

    def predict(self, b: np.ndarray, a: int | str) -> np.ndarray:
        """The distribution of the next state before observing: Σ_s T[a, s, s'] b(s)."""
        ai = _index(self.pomdp.actions, a, "action")
        predicted: np.ndarray = np.asarray(b, dtype=float) @ self.pomdp.T[ai]
        return predicted

    def probability(self, b: np.ndarray, a: int | str, z: int | str) -> float:
        """P(z | b, a), the normaliser of eq. 2.19."""
        ai = _index(self.pomdp.actions, a, "action")
        zi = _index(self.pomdp.observations, z, "observation")
        return float(self.predict(b, ai) @ self.pomdp.O[ai, :, zi])

    def update(self, b: np.ndarray, a: int | str, z: int | str) -> np.ndarray:
        """The posterior b' after doing ``a`` and seeing ``z``.

        Args:
            b: the belief before.
            a: the action, by index or name.
            z: the observation, by index or name.

        Returns:
            b'(s') ∝ O[a, s', z] · Σ_s T[a, s, s'] b(s); ImpossibleObservation when
            P(z | b, a) = 0.
        """
        ai = _index(self.pomdp.actions, a, "action")
        zi = _index(self.pomdp.observations, z, "observation")
        unnormalised = self.predict(b, ai) * self.pomdp.O[ai, :, zi]
        total = float(unnormalised.sum())
        if not total > IMPOSSIBLE_BELOW:
            raise ImpossibleObservation(
                self.pomdp.actions[ai], self.pomdp.observations[zi], np.asarray(b, dtype=float)
            )
        posterior: np.ndarray = unnormalised / total
        return posterior


def support(
    b: np.ndarray, names: list[str], tolerance: float = IMPOSSIBLE_BELOW
) -> dict[str, float]:
    """The states with positive probability, by name, in state order (for printing)."""
    return {names[i]: float(p) for i, p in enumerate(b) if p > tolerance}
