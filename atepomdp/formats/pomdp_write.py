"""Write a TabularPOMDP or SparsePOMDP as a Cassandra ``.POMDP`` file a person can read and
any pomdp-solve release can parse.

The file uses names, lists only non-zero entries, and uses ``*`` where one line covers
many entries (``T: human_A : * : terminal 1.0``, ``O: * : terminal : none 1.0``). Every
T/O line sets entries to their true values, so their order does not matter; a reward
line ``R: a : * : * : * v`` comes before the lines that override it for single states.
Numbers are fixed-point (no exponents: releases before 5.5 do not read them) with the
shortest digits that read back as the same double, so write -> read is exact. T and O are
laid out from one sparse matrix per action whichever form the model has, so the dense
and the sparse form of a model give the same text, and the work grows with the non-zero
entries, not with |S|².
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections import Counter
from pathlib import Path
from typing import Any

import jinja2
import numpy as np
import scipy.sparse as sp

from atepomdp import _io
from atepomdp.pomdp.model import SparsePOMDP, TabularPOMDP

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
    return _fixed(float(value) + 0.0)  # + 0.0: -0.0 is written as 0.0


@functools.lru_cache(maxsize=4096)
def _fixed(value: float) -> str:
    """`fixed` of a float (a model's few distinct numbers recur on many lines)."""
    return np.format_float_positional(value, unique=True, trim="0")


def format_pomdp(model: TabularPOMDP | SparsePOMDP) -> str:
    """The text of the ``.POMDP`` file for ``model`` (validated first: ModelError if bad).

    The last texts made are remembered by the model's content, so a model written, keyed
    and handed to the solver costs one formatting, not three.

    Args:
        model: the model to write.

    Returns:
        The file's text; `parse_pomdp` of it gives the model back exactly.
    """
    key = _content_key(model)
    text = _TEXTS.get(key)
    if text is None:
        text = _format(model)
        _TEXTS[key] = text
        while len(_TEXTS) > _REMEMBERED:
            del _TEXTS[next(iter(_TEXTS))]
    return text


#: how many model texts `format_pomdp` remembers (a solving worker needs one at a time)
_REMEMBERED = 16
_TEXTS: dict[bytes, str] = {}


def content_digest(model: TabularPOMDP | SparsePOMDP) -> str:
    """A hex digest of everything `format_pomdp`'s text is made from: equal digests,
    equal texts. Hashes the arrays, which costs a fraction of formatting them."""
    return _content_key(model).hex()


def _content_key(model: TabularPOMDP | SparsePOMDP) -> bytes:
    """A digest of everything the text is made from: equal digests, equal texts."""
    digest = hashlib.sha256()

    def add(part: bytes) -> None:
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)

    add(type(model).__name__.encode())
    for names in (model.states, model.actions, model.observations, model.header):
        add(repr([str(name) for name in names]).encode())
    add(repr(float(model.discount)).encode())
    for X in (model.T, model.O, model.R, model.start):
        for M in X if isinstance(X, list) else [X]:
            if isinstance(M, np.ndarray):
                add(repr((M.dtype.str, M.shape)).encode())
                add(np.ascontiguousarray(M).tobytes())
            else:  # a sparse matrix of one action
                add(repr((type(M).__name__, M.shape, M.data.dtype.str)).encode())
                for part in (M.data, M.indices, M.indptr):
                    add(np.ascontiguousarray(part).tobytes())
    return digest.digest()


def _format(model: TabularPOMDP | SparsePOMDP) -> str:
    """`format_pomdp` without the memory."""
    model.validate()
    states, actions = model.states, model.actions
    T, O = _per_action(model.T), _per_action(model.O)  # noqa: E741
    template = _ENV.get_template("pomdp.j2")
    return template.render(
        header=[part for line in model.header for part in str(line).splitlines() or [""]],
        discount=fixed(model.discount),
        states=_wrap(states, len("states: ")),
        actions=_wrap(actions, len("actions: ")),
        observations=_wrap(model.observations, len("observations: ")),
        start=_start_line(model.start, states),
        transitions=_probability_lines("T", T, actions, states, states),
        observations_lines=_probability_lines("O", O, actions, states, model.observations),
        rewards=_reward_lines(model.R, actions, states),
    )


def write_pomdp(
    model: TabularPOMDP | SparsePOMDP, path: str | os.PathLike[str], *, durable: bool = True
) -> None:
    """Write ``model`` to ``path`` atomically (readers see the old file or the new one).

    Args:
        model: the model to write (validated first).
        path: the file.
        durable: as for `atepomdp._io.write_bytes`.
    """
    _io.write_text(path, format_pomdp(model), durable=durable)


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


def _per_action(X: Any) -> list[Any]:
    """One CSR matrix per action, columns sorted, without explicit zeros (a dense 3-d
    array's or a SparsePOMDP's list, which already is)."""
    if isinstance(X, np.ndarray):
        return [sp.csr_array(M) for M in X]  # keeps the non-zero entries, in order
    return list(X)


def _same(A: Any, B: Any) -> bool:
    """Whether two CSR matrices of `_per_action`'s form (columns sorted, no explicit zeros)
    hold the same values everywhere: then their arrays are equal."""
    return bool(
        A.shape == B.shape
        and np.array_equal(A.indptr, B.indptr)
        and np.array_equal(A.indices, B.indices)
        and np.array_equal(A.data, B.data)
    )


#: matrices of at most this many entries are compared row by row as dense arrays
_DENSE_COMPARE = 1 << 22


def _rows_differing(A: Any, B: Any) -> np.ndarray:
    """Per row, whether two sparse matrices differ in it."""
    if A.shape[0] * A.shape[1] <= _DENSE_COMPARE:
        return np.asarray((A.toarray() != B.toarray()).any(axis=1))
    return np.asarray(np.diff((A != B).tocsr().indptr) > 0)


def _probability_lines(
    kind: str, X: list[Any], actions: list[str], rows: list[str], columns: list[str]
) -> list[str]:
    """Lines for T (``X[a][s, s']``) or O (``X[a][s', z]``), sparse, with ``*`` where it fits."""
    n_a, n_r = len(X), X[0].shape[0]
    lines: list[str] = []
    if all(_same(X[0], X[a]) for a in range(1, n_a)):
        return _matrix_lines(kind, "*", X[0], np.ones(n_r, dtype=bool), rows, columns)
    differs = np.zeros(n_r, dtype=bool)
    for a in range(1, n_a):
        differs |= _rows_differing(X[a], X[0])
    shared = ~differs
    for r in np.flatnonzero(shared):
        cols, vals = _row(X[0], r)
        lines.extend(_row_lines(kind, "*", rows[r], cols, vals, columns, cols))
    for a, action in enumerate(actions):
        lines.extend(_matrix_lines(kind, action, X[a], ~shared, rows, columns))
    return lines


def _row(M: Any, r: int | np.integer[Any]) -> tuple[np.ndarray, np.ndarray]:
    """Row r of a CSR matrix: its columns (ascending) and values."""
    lo, hi = M.indptr[r], M.indptr[r + 1]  # r: an int or a numpy integer
    return M.indices[lo:hi], M.data[lo:hi]


def _matrix_lines(
    kind: str, label: str, M: Any, emit: np.ndarray, rows: list[str], columns: list[str]
) -> list[str]:
    """Lines setting the rows ``emit`` of one action's matrix (or ``*``'s) to their values."""
    n_r, n_c = M.shape
    if emit.all():
        if kind == "T" and n_r == n_c and _same(M, sp.eye_array(n_r, format="csr")):
            return [f"{kind}: {label}", "identity"]
        if M.nnz == n_r * n_c and np.all(np.equal(M.data, 1.0 / n_c)):
            return [f"{kind}: {label}", "uniform"]
        if M.nnz > (n_r * n_c) // 2:
            return [f"{kind}: {label}", *(_numbers_wrapped(row) for row in M.toarray())]
    lines: list[str] = []
    wild = np.zeros(0, dtype=int)
    if emit.sum() > 1:  # columns every row has, with one value: a `* :` line each
        by_column = M.tocsc()
        by_column.sort_indices()
        full = np.flatnonzero(np.diff(by_column.indptr) == n_r)
        wild = np.array(
            [
                c
                for c in full
                if np.all(
                    by_column.data[by_column.indptr[c] : by_column.indptr[c + 1]]
                    == by_column.data[by_column.indptr[c]]
                )
            ],
            dtype=int,
        )
    for c in wild:
        lines.append(f"{kind}: {label} : * : {columns[c]} {fixed(M[0, c])}")
    covered = np.zeros(n_c, dtype=bool)  # the columns a `* :` line sets
    covered[wild] = True
    for r in np.flatnonzero(emit):
        cols, vals = _row(M, r)
        todo = cols[~covered[cols]] if len(wild) else cols
        if len(todo):
            lines.extend(_row_lines(kind, label, rows[r], cols, vals, columns, todo))
    return lines


def _row_lines(
    kind: str,
    label: str,
    row_name: str,
    cols: np.ndarray,
    vals: np.ndarray,
    columns: list[str],
    todo: np.ndarray,
) -> list[str]:
    """One row's entries ``todo`` (those no ``*`` line covers), the row given by its
    non-zero columns and values: single entries, or the whole row when there are many."""
    if len(todo) > ROW_FORM_AFTER:
        row = np.zeros(len(columns))
        row[cols] = vals
        return [f"{kind}: {label} : {row_name}", _numbers_wrapped(row)]
    value = dict(zip(cols.tolist(), vals.tolist(), strict=True))
    return [f"{kind}: {label} : {row_name} : {columns[c]} {fixed(value[c])}" for c in todo]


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
