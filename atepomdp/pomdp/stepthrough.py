"""Algorithm 5, the POMDP simulation standard: step a policy through a model, record the history.

``stepthrough(pomdp, policy, b0, rng=...)`` yields one ``Step`` (s, a, s', z, r, b, b')
per iteration, like POMDPTools' ``stepthrough``: the action comes from the policy at the
current belief, the next state and observation are drawn from T and O (through the
explicit ``numpy.random.Generator``), the belief is updated with ``DiscreteUpdater``. The
loop ends when it reaches a terminal state (absorbing, reward 0 under every action — the
ATE-POMDPs' ``terminal``) or after ``max_steps``. ``history(steps, pomdp)`` turns the steps
into a tidy pandas frame (with the running total and discounted return), ``belief_history``
into a long frame of (step, state, probability). ``sample_step`` is the one draw of
(s', z, r) that every simulation of a tabular model shares.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd

from atepomdp.errors import StepthroughError
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.model import TabularPOMDP
from atepomdp.pomdp.protocols import Policy, Updater


@dataclass(frozen=True)
class Step:
    """One iteration of Algorithm 5: indices of s, a, s', z, the reward r, and b before/after."""

    t: int
    s: int
    a: int
    sp: int
    z: int
    r: float
    b: np.ndarray
    bp: np.ndarray


def terminal_states(pomdp: TabularPOMDP) -> list[int]:
    """States that every action keeps in place at reward 0 (absorbing and worthless)."""
    n = len(pomdp.states)
    stay = np.all(np.isclose(pomdp.T[:, np.arange(n), np.arange(n)], 1.0), axis=0)
    free = np.all(np.isclose(pomdp.R, 0.0), axis=0)
    return [int(s) for s in np.flatnonzero(stay & free)]


def draw(rng: np.random.Generator, p: np.ndarray) -> int:
    """One index drawn from the distribution p (a single uniform draw, reproducible): how
    every simulation of a tabular model draws a state or an observation."""
    cumulative = np.cumsum(p)
    return int(
        min(np.searchsorted(cumulative, rng.random() * cumulative[-1], side="right"), len(p) - 1)
    )


def sample_step(
    pomdp: TabularPOMDP, s: int, a: int, rng: np.random.Generator
) -> tuple[int, int, float]:
    """One step of the model from true state s under action a: (s', z, r), s' drawn from T
    and then z from O (two uniform draws of ``rng``, in that order)."""
    sp = draw(rng, pomdp.T[a, s])
    z = draw(rng, pomdp.O[a, sp])
    return sp, z, float(pomdp.R[a, s])


def stepthrough(
    pomdp: TabularPOMDP,
    policy: Policy,
    b0: np.ndarray | None = None,
    *,
    s0: int | None = None,
    rng: np.random.Generator | None = None,
    max_steps: int = 1000,
    terminal: Iterable[int] | None = None,
    updater: Updater | None = None,
) -> Iterator[Step]:
    """Run Algorithm 5 and yield each step; s0 is drawn from b0 when not given.

    The true state never leaves the support of T, so the observation it emits always has
    positive probability under the belief (when s0 is in b0's support).

    Args:
        pomdp: the model the world follows and the belief is updated with.
        policy: picks the action at each belief.
        b0: the initial belief (default: the model's start belief).
        s0: the true start state (default: drawn from ``b0``).
        rng: every draw of states and observations (default: seeded with 0).
        max_steps: the most steps to run.
        terminal: states that end the run (default: `terminal_states`).
        updater: the belief filter (default: the exact `DiscreteUpdater`).

    Returns:
        An iterator of `Step` (s, a, s', z, r, b, b').
    """
    b = np.array(pomdp.start if b0 is None else b0, dtype=float)
    if b.shape != (len(pomdp.states),) or not np.isclose(b.sum(), 1.0) or np.any(b < 0):
        raise StepthroughError(f"b0 must be a distribution over the {len(pomdp.states)} states")
    rng = rng if rng is not None else np.random.default_rng(0)
    s = draw(rng, b) if s0 is None else int(s0)
    if not 0 <= s < len(pomdp.states):
        raise StepthroughError(f"start state {s} is out of range")
    if b[s] <= 0:
        raise StepthroughError(
            f"start state {pomdp.states[s]!r} has probability 0 under the initial belief"
        )
    stops = set(terminal_states(pomdp) if terminal is None else terminal)
    updater = updater if updater is not None else DiscreteUpdater(pomdp)
    for t in range(1, max_steps + 1):
        if s in stops:
            return
        a = int(policy.action(b))
        sp, z, r = sample_step(pomdp, s, a, rng)
        bp = updater.update(b, a, z)
        yield Step(t, s, a, sp, z, r, b, bp)
        s, b = sp, bp


def history(steps: Iterable[Step], pomdp: TabularPOMDP) -> pd.DataFrame:
    """The recorded steps as a frame, with the running rewards.

    Args:
        steps: what `stepthrough` yielded.
        pomdp: the model, for the names and the discount.

    Returns:
        One row per step: t, s, a, sp, z, r (names), the running total reward
        ``r_total`` and the running discounted return ``discounted_return``
        (Σ γ^(t-1) r_t, what a solver's V(b0) predicts).
    """
    rows = [
        {
            "t": step.t,
            "s": pomdp.states[step.s],
            "a": pomdp.actions[step.a],
            "sp": pomdp.states[step.sp],
            "z": pomdp.observations[step.z],
            "r": step.r,
        }
        for step in steps
    ]
    frame = pd.DataFrame(rows, columns=["t", "s", "a", "sp", "z", "r"])
    frame["r_total"] = frame["r"].cumsum()
    weights = float(pomdp.discount) ** (frame["t"].to_numpy(dtype=float) - 1.0)
    frame["discounted_return"] = (frame["r"].to_numpy(dtype=float) * weights).cumsum()
    return frame


def belief_history(beliefs: Iterable[np.ndarray], states: list[str]) -> pd.DataFrame:
    """Beliefs b_0, b_1, ... as a long frame (step, state, probability), every state listed."""
    rows = [
        {"step": i, "state": name, "probability": float(p)}
        for i, b in enumerate(beliefs)
        for name, p in zip(states, b, strict=True)
    ]
    return pd.DataFrame(rows, columns=["step", "state", "probability"])
