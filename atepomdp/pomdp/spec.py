"""A tabular POMDP from keywords, with the shorthands of QuickPOMDPs and R's ``POMDP()``.

>>> m = from_spec(
...     states=["tiger-left", "tiger-right"],
...     actions=["listen", "open-left", "open-right"],
...     observations=["tiger-left", "tiger-right"],
...     T={"listen": "identity", "*": "uniform"},
...     O={"listen": [[0.85, 0.15], [0.15, 0.85]], "*": "uniform"},
...     R=[("listen", "*", -1), ("open-left", "tiger-left", -100), ("open-left", "tiger-right", 10),
...        ("open-right", "tiger-left", 10), ("open-right", "tiger-right", -100)],
...     discount=0.75,
... )
>>> m.T.shape, float(m.R[1, 0])
((3, 2, 2), -100.0)

Names: a list, or a count n (``s0 .. s{n-1}``, ``a0 ..``, ``o0 ..``); wherever a state,
action or observation is named, its 0-based index works too.

``T`` (and ``O`` alike, rows over observations): a full array ``[a][s][s']``; a dict by
action (``"*"``: every action not listed) of ``"identity"``, ``"uniform"``, a matrix, or a
dict by state (``"*"`` too) of rows: ``"uniform"``, a state name (certain), a vector, or a
dict ``{next_state: p}``; or a list of ``(action, state, next_state, p)`` entries with
``"*"`` wildcards (later entries override, unset ones are 0: R's data-frame form).

``R``: a full array ``[a][s]``; a dict by action of a number, a vector over states or a
dict by state; or entries ``(action, state, value)`` or ``(action, state, next_state,
observation, value)`` (then R[a, s] = Σ_s' T Σ_z O value, as a ``.POMDP`` file reads).

``start``: ``"uniform"`` (default), a state name, a list of names (uniform over them), a
vector, or ``{state: p}``. Every mistake is a ModelError naming the field and the entry.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from atepomdp.errors import ModelError
from atepomdp.pomdp.model import TabularPOMDP

WILDCARD = "*"


def _names(value: Any, prefix: str, label: str) -> list[str]:
    """A name list, or n generated names."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        if value < 1:
            raise ModelError(f"{label}: need at least one, got {value}")
        return [f"{prefix}{i}" for i in range(int(value))]
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise ModelError(f"{label}: expected a list of names or a count, got {value!r}")
    return [str(v) for v in value]


def _index(names: list[str], key: Any, kind: str, where: str) -> int:
    """The index of a name (or of an index) in a name list, or a ModelError naming it."""
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        if 0 <= key < len(names):
            return int(key)
        raise ModelError(f"{where}: {kind} index {key} is out of range 0..{len(names) - 1}")
    if isinstance(key, str) and key in names:
        return names.index(key)
    shown = ", ".join(names[:10]) + (", ..." if len(names) > 10 else "")
    raise ModelError(f"{where}: no {kind} named {key!r} ({kind}s: {shown})")


def _selection(names: list[str], key: Any, kind: str, where: str) -> list[int]:
    """The indices a key names: every one for the wildcard, else one."""
    if isinstance(key, str) and key == WILDCARD:
        return list(range(len(names)))
    return [_index(names, key, kind, where)]


def _array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray:
    """Numbers of a given shape, or a ModelError saying what was found."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected numbers of shape {shape}, got {value!r}") from None
    if array.shape != shape:
        raise ModelError(f"{where}: expected shape {shape}, got {array.shape}")
    return array


def _row(spec: Any, columns: list[str], kind: str, where: str) -> np.ndarray:
    """One distribution over ``columns``: 'uniform', a name (certain), a vector, a dict."""
    n = len(columns)
    if isinstance(spec, str):
        if spec == "uniform":
            return np.full(n, 1.0 / n)
        row = np.zeros(n)
        row[_index(columns, spec, kind, where)] = 1.0
        return row
    if isinstance(spec, Mapping):
        row = np.zeros(n)
        for key, p in spec.items():
            row[_index(columns, key, kind, where)] = _number(p, f"{where}[{key!r}]")
        return row
    return _array(spec, (n,), where)


def _number(value: Any, where: str) -> float:
    """A finite number, or a ModelError naming the entry."""
    if isinstance(value, bool):
        raise ModelError(f"{where}: expected a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected a number, got {value!r}") from None
    if not np.isfinite(number):
        raise ModelError(f"{where}: {value!r} is not finite")
    return number


def _matrix(
    spec: Any, rows: list[str], columns: list[str], column_kind: str, where: str
) -> np.ndarray:
    """One action's matrix: 'identity', 'uniform', a full matrix or a dict of rows."""
    n_r, n_c = len(rows), len(columns)
    if isinstance(spec, str):
        if spec == "identity":
            if n_r != n_c:
                raise ModelError(
                    f"{where}: 'identity' needs as many {column_kind}s as states ({n_c} and {n_r})"
                )
            return np.eye(n_r)
        if spec == "uniform":
            return np.full((n_r, n_c), 1.0 / n_c)
        raise ModelError(
            f"{where}: {spec!r} is not a shorthand (use 'identity', 'uniform', a matrix or "
            "a dict of rows)"
        )
    if isinstance(spec, Mapping):
        M = np.full((n_r, n_c), np.nan)
        if WILDCARD in spec:
            M[:] = _row(spec[WILDCARD], columns, column_kind, f"{where}[{WILDCARD!r}]")
        for key, row_spec in spec.items():
            if key == WILDCARD:
                continue
            r = _index(rows, key, "state", where)
            M[r] = _row(row_spec, columns, column_kind, f"{where}[{key!r}]")
        missing = [rows[r] for r in range(n_r) if np.isnan(M[r]).any()]
        if missing:
            raise ModelError(
                f"{where}: no row for state {missing[0]!r}"
                + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else "")
                + f"; add it or a {WILDCARD!r} row"
            )
        return M
    return _array(spec, (n_r, n_c), where)


def _probabilities(
    spec: Any,
    label: str,
    actions: list[str],
    rows: list[str],
    columns: list[str],
    column_kind: str,
) -> np.ndarray:
    """T or O from any of the accepted forms, shape (A, rows, columns)."""
    n_a, n_r, n_c = len(actions), len(rows), len(columns)
    if isinstance(spec, Mapping):
        X = np.full((n_a, n_r, n_c), np.nan)
        if WILDCARD in spec:
            X[:] = _matrix(spec[WILDCARD], rows, columns, column_kind, f"{label}[{WILDCARD!r}]")
        for key, action_spec in spec.items():
            if key == WILDCARD:
                continue
            a = _index(actions, key, "action", label)
            X[a] = _matrix(action_spec, rows, columns, column_kind, f"{label}[{key!r}]")
        missing = [actions[a] for a in range(n_a) if np.isnan(X[a]).any()]
        if missing:
            raise ModelError(
                f"{label}: nothing given for action {missing[0]!r}; add it or a {WILDCARD!r} entry"
            )
        return X
    if _is_entries(spec, 4):
        X = np.zeros((n_a, n_r, n_c))
        for i, entry in enumerate(spec):
            where = f"{label} entry {i} {tuple(entry)!r}"
            if len(entry) != 4:
                raise ModelError(f"{where}: expected (action, state, {column_kind}, probability)")
            a_key, r_key, c_key, p = entry
            value = _number(p, where)
            for a in _selection(actions, a_key, "action", where):
                for r in _selection(rows, r_key, "state", where):
                    for c in _selection(columns, c_key, column_kind, where):
                        X[a, r, c] = value
        return X
    return _array(spec, (n_a, n_r, n_c), label)


def _is_entries(spec: Any, width: int) -> bool:
    """Whether a value is a list of entry tuples (its first item holds a name)."""
    if isinstance(spec, (str, Mapping, np.ndarray)) or not isinstance(spec, Sequence) or not spec:
        return False
    first = spec[0]
    return (
        isinstance(first, (tuple, list))
        and len(first) in (width, 3, 5)
        and any(isinstance(item, str) for item in first)
    )


def _rewards(
    spec: Any,
    actions: list[str],
    states: list[str],
    observations: list[str],
    T: np.ndarray,
    O: np.ndarray,  # noqa: E741
) -> np.ndarray:
    """R[a, s] from any of the accepted forms."""
    n_a, n_s = len(actions), len(states)
    if isinstance(spec, Mapping):
        R = np.full((n_a, n_s), np.nan)
        items = [(WILDCARD, spec[WILDCARD])] if WILDCARD in spec else []
        items += [(k, v) for k, v in spec.items() if k != WILDCARD]
        for key, value in items:
            where = f"R[{key!r}]"
            chosen = _selection(actions, key, "action", "R")
            if isinstance(value, Mapping):
                row = np.full(n_s, np.nan) if key == WILDCARD else R[chosen[0]].copy()
                if WILDCARD in value:
                    row[:] = _number(value[WILDCARD], f"{where}[{WILDCARD!r}]")
                for s_key, v in value.items():
                    if s_key != WILDCARD:
                        row[_index(states, s_key, "state", where)] = _number(
                            v, f"{where}[{s_key!r}]"
                        )
            elif isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
                row = np.full(n_s, float(value))
            else:
                row = _array(value, (n_s,), where)
            R[chosen] = row
        holes = np.argwhere(np.isnan(R))
        if holes.size:
            a, s = holes[0]
            raise ModelError(
                f"R: no reward for action {actions[a]!r} in state {states[s]!r}; "
                f"give it or a {WILDCARD!r} entry"
            )
        return R
    if _is_entries(spec, 3):
        R = np.zeros((n_a, n_s))
        cells: dict[tuple[int, int, int, int], float] = {}  # the (a, s, s', z) values so far
        for i, entry in enumerate(spec):
            where = f"R entry {i} {tuple(entry)!r}"
            if len(entry) == 3:
                a_key, s_key, v = entry
                value = _number(v, where)
                for a in _selection(actions, a_key, "action", where):
                    for s in _selection(states, s_key, "state", where):
                        R[a, s] = value
            elif len(entry) == 5:
                a_key, s_key, sp_key, z_key, v = entry
                value = _number(v, where)
                # r(a, s, s', z) enters R[a, s] weighted by T(s'|s,a) O(z|s',a); a later
                # entry for the same (a, s, s', z) replaces the earlier one's share
                for a in _selection(actions, a_key, "action", where):
                    for s in _selection(states, s_key, "state", where):
                        for sp in _selection(states, sp_key, "state", where):
                            for z in _selection(observations, z_key, "observation", where):
                                weight = float(T[a, s, sp] * O[a, sp, z])
                                R[a, s] += weight * (value - cells.get((a, s, sp, z), 0.0))
                                cells[(a, s, sp, z)] = value
            else:
                raise ModelError(
                    f"{where}: expected (action, state, value) or "
                    "(action, state, next_state, observation, value)"
                )
        return R
    return _array(spec, (n_a, n_s), "R")


def _start(spec: Any, states: list[str]) -> np.ndarray:
    """The start belief from its accepted forms."""
    n = len(states)
    if isinstance(spec, str):
        return _row(spec, states, "state", "start")
    if isinstance(spec, Mapping):
        return _row(spec, states, "state", "start")
    if isinstance(spec, Sequence) and spec and all(isinstance(x, str) for x in spec):
        b = np.zeros(n)
        chosen = sorted({_index(states, x, "state", "start") for x in spec})
        b[chosen] = 1.0 / len(chosen)
        return b
    return _array(spec, (n,), "start")


def from_spec(
    *,
    states: Sequence[str] | int,
    actions: Sequence[str] | int,
    observations: Sequence[str] | int,
    T: Any,
    O: Any,  # noqa: E741 - the conventional name of the observation function
    R: Any,
    discount: float,
    start: Any = "uniform",
    header: Sequence[str] = (),
) -> TabularPOMDP:
    """Build and validate a TabularPOMDP from keywords (forms: see the module's doc)."""
    state_names = _names(states, "s", "states")
    action_names = _names(actions, "a", "actions")
    observation_names = _names(observations, "o", "observations")
    T_array = _probabilities(T, "T", action_names, state_names, state_names, "state")
    O_array = _probabilities(O, "O", action_names, state_names, observation_names, "observation")
    R_array = _rewards(R, action_names, state_names, observation_names, T_array, O_array)
    model = TabularPOMDP(
        state_names,
        action_names,
        observation_names,
        T_array,
        O_array,
        R_array,
        _number(discount, "discount"),
        _start(start, state_names),
        header=list(header),
    )
    model.validate()
    return model
