"""A tabular POMDP as numpy arrays plus name lists, validated before it is written or solved,
and the same POMDP with sparse transitions and observations for models too big for dense
arrays.

The arrays follow one fixed order (as in pymdptoolbox): ``T[a, s, s']``, ``O[a, s', z]``
and ``R[a, s]`` (the expected immediate reward of doing ``a`` in ``s``, reward form: a
``values: cost`` file is negated when it is read). `SparsePOMDP` keeps ``T[a]`` and
``O[a]`` as one ``scipy.sparse`` CSR matrix per action (``T[a][s, s']``, ``O[a][s', z]``),
so a 10^4-state ring needs its 3·10^4 entries, not 3·10^8. Names must be usable in a
Cassandra ``.POMDP`` file, so the name rules of that grammar live here too.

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
from typing import Any

import numpy as np
import scipy.sparse as sp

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


class _NamedModel:
    """Sizes and name lookups shared by the dense and the sparse model."""

    states: list[str]
    actions: list[str]
    observations: list[str]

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
        raise NotImplementedError

    def validate(self) -> None:
        """Raise ModelError naming the first problem (and how many more) if the model is bad."""
        found = self.problems()
        if found:
            more = f" (and {len(found) - 1} more problems)" if len(found) > 1 else ""
            raise ModelError(found[0] + more)


@dataclass
class TabularPOMDP(_NamedModel):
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
        _names_as_lists(self)
        for label in ("T", "O", "R", "start"):
            value = getattr(self, label)
            try:
                array = np.asarray(value, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{label} is not an array of numbers: {exc}") from None
            setattr(self, label, array)
        self.discount = _discount_as_float(self.discount)

    def problems(self) -> list[str]:
        """Every reason this is not a proper POMDP, most basic first; empty when valid."""
        found = _all_name_problems(self)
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
        found.extend(_discount_problems(self.discount))
        if bad_shape:
            return found
        found.extend(self._distribution_problems("T", self.T, self.states, self.states))
        found.extend(self._distribution_problems("O", self.O, self.states, self.observations))
        found.extend(_reward_and_start_problems(self))
        return found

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


@dataclass
class SparsePOMDP(_NamedModel):
    """A finite POMDP with sparse dynamics: ``T[a]`` (|S| x |S|) and ``O[a]`` (|S| x |Z|)
    one CSR matrix per action, ``R[a,s]``, discount and start belief dense.

    Built from any per-action matrices (dense or sparse); they are stored as float CSR
    arrays without explicit zeros, columns sorted. ``to_dense()`` and
    ``SparsePOMDP.from_dense(model)`` convert between the two forms exactly.

    >>> from atepomdp.pomdp.examples import tiger
    >>> m = SparsePOMDP.from_dense(tiger())
    >>> m.T[0].nnz, m.validate(), m.to_dense().T.shape
    (2, None, (3, 2, 2))
    """

    states: list[str]
    actions: list[str]
    observations: list[str]
    T: list[Any]  # one scipy.sparse.csr_array per action
    O: list[Any]  # noqa: E741 - the conventional name of the observation function
    R: np.ndarray
    discount: float
    start: np.ndarray
    header: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        """Names become lists, T and O lists of canonical CSR arrays, R and start float
        arrays; a ModelError names the field that cannot be converted."""
        _names_as_lists(self)
        for label in ("T", "O"):
            value = getattr(self, label)
            if isinstance(value, np.ndarray) and value.ndim == 3:
                value = list(value)
            if sp.issparse(value) or not isinstance(value, Iterable):
                raise ModelError(f"{label} must be a list of one matrix per action")
            try:
                setattr(self, label, [_canonical_csr(matrix) for matrix in value])
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{label} is not a list of numeric matrices: {exc}") from None
        for label in ("R", "start"):
            try:
                setattr(self, label, np.asarray(getattr(self, label), dtype=float))
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{label} is not an array of numbers: {exc}") from None
        self.discount = _discount_as_float(self.discount)

    @classmethod
    def from_dense(cls, model: TabularPOMDP) -> SparsePOMDP:
        """The same model with its T and O as sparse matrices (values kept exactly)."""
        return cls(
            list(model.states),
            list(model.actions),
            list(model.observations),
            list(model.T),
            list(model.O),
            model.R.copy(),
            model.discount,
            model.start.copy(),
            header=list(model.header),
        )

    def to_dense(self) -> TabularPOMDP:
        """The same model as dense arrays (|A||S|² + |A||S||Z| numbers: small models only)."""
        return TabularPOMDP(
            list(self.states),
            list(self.actions),
            list(self.observations),
            np.array([matrix.toarray() for matrix in self.T]),
            np.array([matrix.toarray() for matrix in self.O]),
            self.R.copy(),
            self.discount,
            self.start.copy(),
            header=list(self.header),
        )

    def problems(self) -> list[str]:
        """Every reason this is not a proper POMDP, most basic first; empty when valid."""
        found = _all_name_problems(self)
        n_s, n_a, n_z = self.n_states, self.n_actions, self.n_observations
        bad_shape = False
        for label, matrices, shape in (("T", self.T, (n_s, n_s)), ("O", self.O, (n_s, n_z))):
            if len(matrices) != n_a:
                found.append(f"{label} has {len(matrices)} matrices, expected one per action")
                bad_shape = True
            for a, matrix in enumerate(matrices[:n_a]):
                if matrix.shape != shape:
                    found.append(f"{label}[{a}] has shape {matrix.shape}, expected {shape}")
                    bad_shape = True
        dense: tuple[tuple[str, np.ndarray, tuple[int, ...]], ...] = (
            ("R", self.R, (n_a, n_s)),
            ("start", self.start, (n_s,)),
        )
        for label, array, want in dense:
            if np.shape(array) != want:
                found.append(f"{label} has shape {np.shape(array)}, expected {want}")
                bad_shape = True
        found.extend(_discount_problems(self.discount))
        if bad_shape:
            return found
        found.extend(self._distribution_problems("T", self.T, self.states))
        found.extend(self._distribution_problems("O", self.O, self.observations))
        found.extend(_reward_and_start_problems(self))
        return found

    def _distribution_problems(
        self, label: str, matrices: list[Any], columns: list[str]
    ) -> list[str]:
        """Entries that are not probabilities and rows that do not sum to 1, per action."""
        found: list[str] = []
        extra = 0
        rows = "T row (action, state)" if label == "T" else "O row (action, end state)"
        for a, matrix in enumerate(matrices):
            data = matrix.data
            for k in np.flatnonzero(~np.isfinite(data) | (data < 0) | (data > 1 + PROB_TOLERANCE)):
                r = int(np.searchsorted(matrix.indptr, k, side="right") - 1)
                if len(found) >= 5:
                    extra += 1
                    continue
                found.append(
                    f"{label}[{self.actions[a]}, {self.states[r]}, {columns[matrix.indices[k]]}]"
                    f" = {float(data[k])!r} is not a probability"
                )
            sums = np.asarray(matrix.sum(axis=1)).ravel()
            for row in np.flatnonzero(np.abs(sums - 1.0) > PROB_TOLERANCE):
                if len(found) >= 10:
                    extra += 1
                    continue
                found.append(
                    f"{rows} ({self.actions[a]}, {self.states[row]}) sums to {sums[row]:.6f}, "
                    f"not 1 (within {PROB_TOLERANCE:g})"
                )
        if extra > 0:
            found.append(f"{extra} further bad entries or rows in {label}")
        return found


#: Either form of a model: what the writer, the belief update and the solver accept.
AnyPOMDP = TabularPOMDP | SparsePOMDP


def _canonical_csr(matrix: object) -> Any:
    """A float CSR array without explicit zeros, its columns sorted (a copy)."""
    csr = sp.csr_array(matrix, dtype=float, copy=True)
    if csr.ndim != 2:
        raise ValueError(f"a matrix has {csr.ndim} dimensions")
    csr.sum_duplicates()
    csr.eliminate_zeros()
    csr.sort_indices()
    return csr


def _names_as_lists(model: Any) -> None:
    """Accept any sequences of names (and header lines): they become lists, or a ModelError
    names the field that is not one."""
    for label in ("states", "actions", "observations", "header"):
        value = getattr(model, label)
        if isinstance(value, str) or not isinstance(value, Iterable):
            raise ModelError(f"{label} must be a list of names, got {type(value).__name__}")
        setattr(model, label, list(value))


def _discount_as_float(discount: Any) -> Any:
    """A numeric discount as a float; anything else as it is (`problems` reports it)."""
    if isinstance(discount, (int, float, np.integer, np.floating)) and not isinstance(
        discount, bool
    ):
        return float(discount)
    return discount


def _discount_problems(discount: object) -> list[str]:
    """The discount when it is not a number in [0, 1]."""
    if not isinstance(discount, (int, float, np.floating)) or not 0.0 <= float(discount) <= 1.0:
        return [f"discount {discount!r} is outside [0, 1]"]
    return []


def _all_name_problems(model: _NamedModel) -> list[str]:
    """Problems of the three name lists."""
    found: list[str] = []
    for kind, names in (
        ("state", model.states),
        ("action", model.actions),
        ("observation", model.observations),
    ):
        found.extend(_name_list_problems(kind, names))
    return found


def _reward_and_start_problems(model: TabularPOMDP | SparsePOMDP) -> list[str]:
    """Non-finite rewards; a start belief that is not a distribution."""
    found: list[str] = []
    if not np.all(np.isfinite(model.R)):
        a, s = np.argwhere(~np.isfinite(model.R))[0]
        found.append(f"R[{model.actions[a]}, {model.states[s]}] is not finite")
    start = np.asarray(model.start, dtype=float)
    if not np.all(np.isfinite(start)) or np.any(start < 0):
        s = int(np.argmax(~np.isfinite(start) | (start < 0)))
        found.append(f"start[{model.states[s]}] = {float(start[s])!r} is not a probability")
    elif abs(start.sum() - 1.0) > PROB_TOLERANCE:
        found.append(f"start sums to {start.sum():.6f}, not 1 (within {PROB_TOLERANCE:g})")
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
