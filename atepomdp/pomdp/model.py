"""A tabular POMDP as numpy arrays plus name lists, validated before it is written or solved.

The arrays follow one fixed order (as in pymdptoolbox): ``T[a, s, s']``, ``O[a, s', z]``
and ``R[a, s]`` (the expected immediate reward of doing ``a`` in ``s``, reward form: a
``values: cost`` file is negated when it is read). Names must be usable in a Cassandra
``.POMDP`` file, so the name rules of that grammar live here too.

>>> from atepomdp.pomdp.examples import tiger
>>> m = tiger()
>>> m.n_states, m.n_actions, m.n_observations
(2, 3, 2)
>>> m.validate()
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from atepomdp.errors import ModelError

#: A probability row may miss 1 by this much (the original pomdp-solve's tolerance).
PROB_TOLERANCE = 1e-5

#: Names in a ``.POMDP`` file: a letter, then letters, digits, ``_`` or ``-``.
NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")

#: Keywords of the ``.POMDP`` grammar; the original's lexer never reads them as names.
RESERVED_WORDS = frozenset(
    {
        "discount", "values", "states", "actions", "observations", "T", "O", "R",
        "uniform", "identity", "reward", "cost", "start", "include", "exclude", "reset",
    }
)  # fmt: skip


def name_problem(name: object) -> str | None:
    """Why ``name`` cannot be a state/action/observation name in a ``.POMDP`` file, or None."""
    if not isinstance(name, str):
        return f"{name!r} is not a string"
    if name in RESERVED_WORDS:
        return f"{name!r} is a reserved word of the .POMDP grammar"
    if not NAME_PATTERN.match(name):
        return f"{name!r} is not a valid name (a letter, then letters, digits, '_' or '-')"
    return None


@dataclass
class TabularPOMDP:
    """A finite POMDP: names, ``T[a,s,s']``, ``O[a,s',z]``, ``R[a,s]``, discount, start belief.

    ``header`` holds comment lines written at the top of the ``.POMDP`` file (without ``#``).
    """

    states: list[str]
    actions: list[str]
    observations: list[str]
    T: np.ndarray
    O: np.ndarray  # noqa: E741 - the conventional name of the observation function
    R: np.ndarray
    discount: float
    start: np.ndarray
    header: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        """Accept any sequences (nested lists, tuples, arrays): names become lists and the
        numbers float arrays, or a ModelError names the field that is neither."""
        for label in ("states", "actions", "observations", "header"):
            value = getattr(self, label)
            if isinstance(value, str) or not isinstance(value, Iterable):
                raise ModelError(f"{label} must be a list of names, got {type(value).__name__}")
            setattr(self, label, list(value))
        for label in ("T", "O", "R", "start"):
            value = getattr(self, label)
            try:
                array = np.asarray(value, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{label} is not an array of numbers: {exc}") from None
            setattr(self, label, array)
        if isinstance(self.discount, (int, float, np.integer, np.floating)) and not isinstance(
            self.discount, bool
        ):
            self.discount = float(self.discount)

    @property
    def n_states(self) -> int:
        """|S|."""
        return len(self.states)

    @property
    def n_actions(self) -> int:
        """|A|."""
        return len(self.actions)

    @property
    def n_observations(self) -> int:
        """|Z|."""
        return len(self.observations)

    def state_index(self, name: str) -> int:
        """Index of a state by name (ModelError when unknown)."""
        return _index(self.states, name, "state")

    def action_index(self, name: str) -> int:
        """Index of an action by name (ModelError when unknown)."""
        return _index(self.actions, name, "action")

    def observation_index(self, name: str) -> int:
        """Index of an observation by name (ModelError when unknown)."""
        return _index(self.observations, name, "observation")

    def problems(self) -> list[str]:
        """Every reason this is not a proper POMDP, most basic first; empty when valid."""
        found: list[str] = []
        for kind, names in (
            ("state", self.states),
            ("action", self.actions),
            ("observation", self.observations),
        ):
            found.extend(_name_list_problems(kind, names))
        n_s, n_a, n_z = self.n_states, self.n_actions, self.n_observations
        shapes = {
            "T": (self.T, (n_a, n_s, n_s), "(actions, states, states)"),
            "O": (self.O, (n_a, n_s, n_z), "(actions, states, observations)"),
            "R": (self.R, (n_a, n_s), "(actions, states)"),
            "start": (self.start, (n_s,), "(states,)"),
        }
        bad_shape = False
        for label, (array, shape, meaning) in shapes.items():
            got = np.shape(array)
            if got != shape:
                found.append(f"{label} has shape {got}, expected {shape} {meaning}")
                bad_shape = True
        if not isinstance(self.discount, (int, float, np.floating)) or not (
            0.0 <= float(self.discount) <= 1.0
        ):
            found.append(f"discount {self.discount!r} is outside [0, 1]")
        if bad_shape:
            return found
        found.extend(self._distribution_problems("T", self.T, self.states, self.states))
        found.extend(self._distribution_problems("O", self.O, self.states, self.observations))
        if not np.all(np.isfinite(self.R)):
            a, s = np.argwhere(~np.isfinite(self.R))[0]
            found.append(f"R[{self.actions[a]}, {self.states[s]}] is not finite")
        start = np.asarray(self.start, dtype=float)
        if not np.all(np.isfinite(start)) or np.any(start < 0):
            s = int(np.argmax(~np.isfinite(start) | (start < 0)))
            found.append(f"start[{self.states[s]}] = {float(start[s])!r} is not a probability")
        elif abs(start.sum() - 1.0) > PROB_TOLERANCE:
            found.append(f"start sums to {start.sum():.6f}, not 1 (within {PROB_TOLERANCE:g})")
        return found

    def validate(self) -> None:
        """Raise ModelError naming the first problem (and how many more) if the model is bad."""
        found = self.problems()
        if found:
            more = f" (and {len(found) - 1} more problems)" if len(found) > 1 else ""
            raise ModelError(found[0] + more)

    def _distribution_problems(
        self, label: str, array: np.ndarray, rows: list[str], columns: list[str]
    ) -> list[str]:
        """Negative, non-finite or non-normalised rows of T or O, named by action and row."""
        found: list[str] = []
        bad = ~np.isfinite(array) | (array < 0) | (array > 1 + PROB_TOLERANCE)
        for a, r, c in np.argwhere(bad)[:5]:
            found.append(
                f"{label}[{self.actions[a]}, {rows[r]}, {columns[c]}] = {float(array[a, r, c])!r} "
                "is not a probability"
            )
        sums = array.sum(axis=2)
        off = np.abs(sums - 1.0) > PROB_TOLERANCE
        for a, r in np.argwhere(off)[:5]:
            what = "T row (action, state)" if label == "T" else "O row (action, end state)"
            found.append(
                f"{what} ({self.actions[a]}, {rows[r]}) sums to {sums[a, r]:.6f}, "
                f"not 1 (within {PROB_TOLERANCE:g})"
            )
        extra = int(bad.sum()) + int(off.sum()) - len(found)
        if extra > 0:
            found.append(f"{extra} further bad entries or rows in {label}")
        return found


def _name_list_problems(kind: str, names: list[str]) -> list[str]:
    """Empty, invalid, reserved or duplicate names in one of the three name lists."""
    if len(names) == 0:
        return [f"no {kind}s"]
    found = []
    seen: set[str] = set()
    for name in names:
        why = name_problem(name)
        if why is not None:
            found.append(f"{kind} name {why}")
        elif name in seen:
            found.append(f"{kind} name {name!r} appears twice")
        seen.add(name)
    return found


def _index(names: list[str], name: str, kind: str) -> int:
    """Position of ``name`` in ``names`` or a ModelError saying which kind is unknown."""
    try:
        return names.index(name)
    except ValueError:
        raise ModelError(f"no {kind} named {name!r}") from None
