"""Write a TabularPOMDP as a Cassandra ``.POMDP`` file a person can read and any
pomdp-solve release can parse.

The file uses names, lists only non-zero entries, and uses ``*`` where one line covers
many entries (``T: human_A : * : terminal 1.0``, ``O: * : terminal : none 1.0``). Every
T/O line sets entries to their true values, so their order does not matter; a reward
line ``R: a : * : * : * v`` comes before the lines that override it for single states.
Numbers are fixed-point (no exponents: releases before 5.5 do not read them) with the
shortest digits that read back as the same double, so write -> read is exact.
"""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import jinja2
import numpy as np

from atepomdp import _io
from atepomdp.pomdp.model import TabularPOMDP

#: Rows with more non-zero entries than this are written whole (``T: a : s`` + numbers).
ROW_FORM_AFTER = 4
_WRAP = 100

_ENV = jinja2.Environment(
    loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
    undefined=jinja2.StrictUndefined,
    keep_trailing_newline=True,
    autoescape=False,
)


def fixed(value: float) -> str:
    """The shortest fixed-point text that reads back as exactly ``value``.

    >>> fixed(1.0), fixed(-100.0), fixed(1e-06), fixed(1 / 3)
    ('1.0', '-100.0', '0.000001', '0.3333333333333333')
    """
    return np.format_float_positional(float(value) + 0.0, unique=True, trim="0")


def format_pomdp(model: TabularPOMDP) -> str:
    """The text of the ``.POMDP`` file for ``model`` (validated first: ModelError if bad).

    Args:
        model: the model to write.

    Returns:
        The file's text; `parse_pomdp` of it gives the model back exactly.
    """
    model.validate()
    states, actions = model.states, model.actions
    template = _ENV.get_template("pomdp.j2")
    return template.render(
        header=[part for line in model.header for part in str(line).splitlines() or [""]],
        discount=fixed(model.discount),
        states=_wrap(states, len("states: ")),
        actions=_wrap(actions, len("actions: ")),
        observations=_wrap(model.observations, len("observations: ")),
        start=_start_line(model.start, states),
        transitions=_probability_lines("T", model.T, actions, states, states),
        observations_lines=_probability_lines("O", model.O, actions, states, model.observations),
        rewards=_reward_lines(model.R, actions, states),
    )


def write_pomdp(model: TabularPOMDP, path: str | os.PathLike[str]) -> None:
    """Write ``model`` to ``path`` atomically (readers see the old file or the new one).

    Args:
        model: the model to write (validated first).
        path: the file.
    """
    _io.write_text(path, format_pomdp(model))


def _wrap(names: list[str], indent: int) -> str:
    """Names separated by spaces, wrapped before ~100 columns with aligned continuations."""
    lines, current = [], ""
    for name in names:
        if current and indent + len(current) + 1 + len(name) > _WRAP:
            lines.append(current)
            current = name
        else:
            current = f"{current} {name}" if current else name
    lines.append(current)
    return ("\n" + " " * indent).join(lines)


def _start_line(start: np.ndarray, states: list[str]) -> str:
    """``start: uniform``, ``start: s``, ``start include: ...`` or the whole vector."""
    support = np.flatnonzero(start)
    k = len(support)
    if np.all(start[support] == 1.0 / k):
        if k == len(states):
            return "start: uniform"
        if k == 1:
            return f"start: {states[support[0]]}"
        names = [states[i] for i in support]
        return "start include: " + _wrap(names, len("start include: "))
    return "start:\n" + _numbers_wrapped(start)


def _numbers_wrapped(values: np.ndarray) -> str:
    """Numbers on lines of at most ~100 columns."""
    return _wrap([fixed(v) for v in values], 0)


def _probability_lines(
    kind: str, X: np.ndarray, actions: list[str], rows: list[str], columns: list[str]
) -> list[str]:
    """Lines for T (``X[a, s, s']``) or O (``X[a, s', z]``), sparse, with ``*`` where it fits."""
    n_a, n_r, _ = X.shape
    lines: list[str] = []
    if all(np.array_equal(X[0], X[a]) for a in range(1, n_a)):
        return _matrix_lines(kind, "*", X[0], np.ones(n_r, dtype=bool), rows, columns)
    shared = np.all(np.equal(X, X[:1]), axis=(0, 2))
    for r in np.flatnonzero(shared):
        lines.extend(_row_lines(kind, "*", rows[r], X[0, r], columns, np.flatnonzero(X[0, r])))
    for a, action in enumerate(actions):
        lines.extend(_matrix_lines(kind, action, X[a], ~shared, rows, columns))
    return lines


def _matrix_lines(
    kind: str, label: str, M: np.ndarray, emit: np.ndarray, rows: list[str], columns: list[str]
) -> list[str]:
    """Lines setting the rows ``emit`` of one action's matrix (or ``*``'s) to their values."""
    n_r, n_c = M.shape
    if emit.all():
        if kind == "T" and np.array_equal(M, np.eye(n_r)):
            return [f"{kind}: {label}", "identity"]
        if np.all(np.equal(M, 1.0 / n_c)):
            return [f"{kind}: {label}", "uniform"]
        if np.count_nonzero(M) > M.size // 2:
            return [f"{kind}: {label}", *(_numbers_wrapped(row) for row in M)]
    lines: list[str] = []
    constant = np.all(np.equal(M, M[:1]), axis=0) & (M[0] != 0)
    wild = np.flatnonzero(constant) if emit.sum() > 1 else np.zeros(0, dtype=int)
    for c in wild:
        lines.append(f"{kind}: {label} : * : {columns[c]} {fixed(M[0, c])}")
    todo = (M != 0) & emit[:, None]
    todo[:, wild] = False
    counts = todo.sum(axis=1)
    for r in np.flatnonzero(counts):
        lines.extend(_row_lines(kind, label, rows[r], M[r], columns, np.flatnonzero(todo[r])))
    return lines


def _row_lines(
    kind: str, label: str, row_name: str, row: np.ndarray, columns: list[str], todo: np.ndarray
) -> list[str]:
    """One row's entries ``todo`` (those no ``*`` line covers): single entries, or the
    whole row when there are many."""
    if len(todo) > ROW_FORM_AFTER:
        return [f"{kind}: {label} : {row_name}", _numbers_wrapped(row)]
    return [f"{kind}: {label} : {row_name} : {columns[c]} {fixed(row[c])}" for c in todo]


def _reward_lines(R: np.ndarray, actions: list[str], states: list[str]) -> list[str]:
    """``R: a : * : * : * v`` for an action's most common reward, then the exceptions."""
    n_a = R.shape[0]
    if all(np.array_equal(R[0], R[a]) for a in range(1, n_a)):
        return _action_rewards("*", R[0], states)
    lines: list[str] = []
    for a, action in enumerate(actions):
        lines.extend(_action_rewards(action, R[a], states))
    return lines


def _action_rewards(label: str, values: np.ndarray, states: list[str]) -> list[str]:
    """Reward lines of one action (or ``*``): a default line when it saves lines."""
    counts = Counter(float(v) for v in values)
    base, count = max(counts.items(), key=lambda item: (item[1], item[0] != 0.0))
    lines = []
    if base != 0.0 and count > 1:
        lines.append(f"R: {label} : * : * : * {fixed(base)}")
    else:
        base = 0.0
    for s, value in enumerate(values):
        if float(value) != base:
            lines.append(f"R: {label} : {states[s]} : * : * {fixed(value)}")
    return lines
