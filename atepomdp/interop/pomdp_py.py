"""Tabular models to and from pomdp_py (needs the ``interop`` extra).

``from_pomdp_py(agent_or_problem, discount)`` enumerates a pomdp_py agent's states,
actions and observations (``agent.all_states`` ...), asks its models for every
probability, and returns a TabularPOMDP: ``T[a, s, s'] = transition_model.probability(s',
s, a)``, ``O[a, s', z] = observation_model.probability(z, s', a)``, ``R[a, s] = Σ_s' T ·
reward_model.sample(s, a, s')``, the start belief from ``agent.init_belief``. Index i is
the i-th object of the agent's enumeration (``order="name"`` sorts by name instead, for an
enumeration that comes from a set). Names are ``str(obj)``, made valid for a ``.POMDP``
file (other characters become ``_``, a leading non-letter gets an ``x``, clashes a suffix).

``to_pomdp_py(model)`` is a ``pomdp_py.Agent`` over `TabularState`/`TabularAction`/
`TabularObservation` objects (one per name) whose models read the arrays; its sampling
uses its own seeded ``random.Random``.

Not supported: spaces pomdp_py cannot enumerate (continuous or sampled-only models:
``NotImplementedError`` from ``get_all_states`` and alike), stochastic rewards (each
(s, a, s') is sampled once, so only a deterministic reward model is carried over
faithfully), and beliefs that are not distributions over the enumerated states.
pomdp_py agents carry no discount, hence the argument.
"""

from __future__ import annotations

import functools
import random
import re
from typing import Any

import numpy as np

from atepomdp.errors import InteropError
from atepomdp.interop import require
from atepomdp.pomdp.model import RESERVED_WORDS, TabularPOMDP

ORDERS = ("given", "name")


def _enumerated(agent: Any, what: str) -> list[Any]:
    """One of the agent's spaces as a list, or an InteropError saying it is not finite."""
    try:
        items = list(getattr(agent, f"all_{what}"))
    except NotImplementedError:
        raise InteropError(
            f"the pomdp_py agent cannot enumerate its {what} (get_all_{what} is not "
            "implemented): only finite, enumerable models can be carried over"
        ) from None
    if not items:
        raise InteropError(f"the pomdp_py agent has no {what}")
    return items


def valid_names(objects: list[Any]) -> list[str]:
    """``str(obj)`` for each object, made a valid and unique ``.POMDP`` name."""
    out: list[str] = []
    seen: set[str] = set()
    for obj in objects:
        name = re.sub(r"[^A-Za-z0-9_-]", "_", str(obj)) or "x"
        if not name[0].isalpha():
            name = f"x{name}"
        if name in RESERVED_WORDS:
            name = f"{name}_"
        base, k = name, 2
        while name in seen:
            name = f"{base}-{k}"
            k += 1
        seen.add(name)
        out.append(name)
    return out


def from_pomdp_py(
    agent_or_problem: Any, discount: float = 0.95, order: str = "given"
) -> TabularPOMDP:
    """The TabularPOMDP of a pomdp_py ``Agent`` (or of a ``POMDP`` problem's agent)."""
    require("pomdp_py", "pomdp-py")
    if order not in ORDERS:
        raise InteropError(f"order must be one of {', '.join(ORDERS)}, got {order!r}")
    agent = getattr(agent_or_problem, "agent", agent_or_problem)
    spaces = {what: _enumerated(agent, what) for what in ("states", "actions", "observations")}
    if order == "name":
        spaces = {what: sorted(items, key=str) for what, items in spaces.items()}
    states, actions, observations = spaces["states"], spaces["actions"], spaces["observations"]
    n_s, n_a, n_z = len(states), len(actions), len(observations)
    T = np.zeros((n_a, n_s, n_s))
    O = np.zeros((n_a, n_s, n_z))  # noqa: E741
    R = np.zeros((n_a, n_s))
    transition, observation, reward = (
        agent.transition_model,
        agent.observation_model,
        agent.reward_model,
    )
    for a, action in enumerate(actions):
        for i, s in enumerate(states):
            for j, sp in enumerate(states):
                T[a, i, j] = float(transition.probability(sp, s, action))
            for j, sp in enumerate(states):
                if T[a, i, j] > 0:
                    R[a, i] += T[a, i, j] * float(reward.sample(s, action, sp))
        for j, sp in enumerate(states):
            for k, z in enumerate(observations):
                O[a, j, k] = float(observation.probability(z, sp, action))
    belief = getattr(agent, "init_belief", None)
    belief = agent.belief if belief is None else belief
    try:
        start = np.array([float(belief[s]) for s in states])
    except (KeyError, TypeError) as exc:
        raise InteropError(
            f"the agent's initial belief is not a distribution over its states: {exc}"
        ) from None
    if not start.sum() > 0:
        raise InteropError("the agent's initial belief gives its states no probability")
    model = TabularPOMDP(
        valid_names(states),
        valid_names(actions),
        valid_names(observations),
        T,
        O,
        R,
        discount,
        start / start.sum(),
        header=[f"Carried over from pomdp_py ({type(agent).__name__})"],
    )
    model.validate()
    return model


class _Named:
    """A tabular model's state, action or observation: its name and index, equal when the
    kinds and the indices are."""

    kind = ""

    def __init__(self, name: str, index: int) -> None:
        self.name, self.index = name, index

    def __hash__(self) -> int:
        return hash((self.kind, self.index))

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and isinstance(other, _Named) and other.index == self.index

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        return f"Tabular{self.kind}({self.name!r})"


class _Transitions:
    """T of a tabular model."""

    def __init__(self, T: np.ndarray, states: list[_Named], rng: random.Random) -> None:
        self.T, self.states, self.rng = T, states, rng

    def probability(self, next_state: _Named, state: _Named, action: _Named) -> float:
        return float(self.T[action.index, state.index, next_state.index])

    def sample(self, state: _Named, action: _Named) -> _Named:
        weights = self.T[action.index, state.index]
        return self.rng.choices(self.states, weights=list(weights))[0]

    def get_all_states(self) -> list[_Named]:
        return list(self.states)


class _Observations:
    """O of a tabular model."""

    def __init__(self, O: np.ndarray, observations: list[_Named], rng: random.Random) -> None:  # noqa: E741
        self.O, self.observations, self.rng = O, observations, rng

    def probability(self, observation: _Named, next_state: _Named, action: _Named) -> float:
        return float(self.O[action.index, next_state.index, observation.index])

    def sample(self, next_state: _Named, action: _Named) -> _Named:
        weights = self.O[action.index, next_state.index]
        return self.rng.choices(self.observations, weights=list(weights))[0]

    def get_all_observations(self) -> list[_Named]:
        return list(self.observations)


class _Rewards:
    """R of a tabular model (the expected reward of the action in the state)."""

    def __init__(self, R: np.ndarray) -> None:
        self.R = R

    def sample(self, state: _Named, action: _Named, next_state: _Named) -> float:
        return float(self.R[action.index, state.index])


class _Actions:
    """Every action, drawn uniformly for rollouts."""

    def __init__(self, actions: list[_Named], rng: random.Random) -> None:
        self.actions, self.rng = actions, rng

    def sample(self, state: _Named) -> _Named:
        return self.rng.choice(self.actions)

    def rollout(self, state: _Named, history: Any = None) -> _Named:
        return self.rng.choice(self.actions)

    def get_all_actions(self, state: _Named | None = None, history: Any = None) -> list[_Named]:
        return list(self.actions)


@functools.cache
def _classes() -> dict[str, type]:
    """The pomdp_py classes of `to_pomdp_py`, built once pomdp_py is importable: each is
    the tabular implementation above in front of pomdp_py's base class (made at run time,
    since pomdp_py is optional)."""
    pomdp_py = require("pomdp_py", "pomdp-py")

    def named(kind: str) -> type:
        doc = f"A tabular model's {kind.lower()}: its name and index."
        base = getattr(pomdp_py, kind)
        return type(f"Tabular{kind}", (_Named, base), {"kind": kind, "__doc__": doc})

    def model(name: str, tabular: type, base_name: str) -> type:
        base = getattr(pomdp_py, base_name)
        return type(name, (tabular, base), {"__doc__": tabular.__doc__})

    return {
        "State": named("State"),
        "Action": named("Action"),
        "Observation": named("Observation"),
        "Transitions": model("Transitions", _Transitions, "TransitionModel"),
        "Observations": model("Observations", _Observations, "ObservationModel"),
        "Rewards": model("Rewards", _Rewards, "RewardModel"),
        "Actions": model("Actions", _Actions, "RolloutPolicy"),
    }


def to_pomdp_py(model: TabularPOMDP, seed: int = 0) -> Any:
    """A ``pomdp_py.Agent`` for a tabular model (its samplers seeded with ``seed``)."""
    pomdp_py = require("pomdp_py", "pomdp-py")
    model.validate()
    kinds = _classes()
    rng = random.Random(seed)
    states = [kinds["State"](name, i) for i, name in enumerate(model.states)]
    actions = [kinds["Action"](name, i) for i, name in enumerate(model.actions)]
    observations = [kinds["Observation"](name, i) for i, name in enumerate(model.observations)]
    belief = pomdp_py.Histogram({s: float(p) for s, p in zip(states, model.start, strict=True)})
    return pomdp_py.Agent(
        belief,
        kinds["Actions"](actions, rng),
        kinds["Transitions"](np.asarray(model.T, dtype=float), states, rng),
        kinds["Observations"](np.asarray(model.O, dtype=float), observations, rng),
        kinds["Rewards"](np.asarray(model.R, dtype=float)),
    )
