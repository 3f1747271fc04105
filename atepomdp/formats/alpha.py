"""pomdp-solve's `.alpha` text: a value function, one vector after another.

Per vector a line with the action index, a line with |S| values, a blank line.
`parse_alpha(text)` reads it (the number of states from the first vector), `format_alpha`
writes it in pomdp-solve's own layout (`%.25f` values, a space after each). Every value must
be finite and every action an index from 0 to `MAX_INDEX`; anything else is a located
`SolverFileError`, as is a file that is not text.
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np

from atepomdp import _io
from atepomdp.errors import SolverFileError
from atepomdp.pomdp.policy import AlphaVectors

#: the largest index (an action, a node) a solver file may hold: a C int
MAX_INDEX = 2**31 - 1


def parse_alpha(text: str, source: str = "<string>") -> AlphaVectors:
    """The value function of a `.alpha` text; `source` names it in errors.

    A well-formed text is read at numpy's speed (`_parse_well_formed`, the same floats);
    any other goes through the line-by-line reader, which locates what is wrong.
    """
    fast = _parse_well_formed(text)
    if fast is not None:
        return fast
    return _parse_located(text, source)


def _parse_well_formed(text: str) -> AlphaVectors | None:
    """The value function of a text laid out as `parse_alpha` wants, or None when it is
    not (the located reader then says why).

    A solver's `.alpha` holds up to a million values, which float() one at a time reads
    three times slower than numpy's text reader; both round each decimal to the nearest
    double, so the values are the same bits (`tests/formats` checks it on solver output).
    """
    rows = [line for line in text.splitlines() if line and not line.isspace()]
    if not rows or len(rows) % 2:
        return None
    try:
        actions = [int(line) for line in rows[0::2]]  # one token a line, as `index` reads it
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy's warnings mark text float() would refuse
            values = np.loadtxt(rows[1::2], dtype=np.float64, comments=None, ndmin=2)
    except (ValueError, OverflowError, TypeError, Warning):
        return None
    if min(actions) < 0 or max(actions) > MAX_INDEX or not np.isfinite(values).all():
        return None
    if values.shape[0] != len(actions):
        return None
    return AlphaVectors(np.array(actions, dtype=int), values)


def _parse_located(text: str, source: str) -> AlphaVectors:
    """`parse_alpha` line by line: every problem a `SolverFileError` at its place."""
    lines = text.splitlines()
    actions: list[int] = []
    vectors: list[list[float]] = []
    expect_action = True
    for number, raw in enumerate(lines, start=1):
        tokens = raw.split()
        if not tokens:
            continue
        if expect_action:
            if len(tokens) != 1:
                raise SolverFileError("expected one action index", source, number, 1)
            actions.append(index(tokens[0], source, number, raw, "action"))
            expect_action = False
            continue
        values = [_float(t, source, number, raw) for t in tokens]
        if vectors and len(values) != len(vectors[0]):
            raise SolverFileError(
                f"vector has {len(values)} values, the first had {len(vectors[0])}",
                source,
                number,
                1,
            )
        vectors.append(values)
        expect_action = True
    if not expect_action:
        raise SolverFileError("action index without a vector", source, len(lines), 1)
    if not vectors:
        raise SolverFileError("no vectors", source, 1, 1)
    return AlphaVectors(np.array(actions, dtype=int), np.array(vectors, dtype=float))


def read_alpha(path: str | os.PathLike[str]) -> AlphaVectors:
    """Read a `.alpha` file (`parse_alpha` of its text)."""
    return parse_alpha(read_solver_text(path), source=str(path))


def read_solver_text(path: str | os.PathLike[str]) -> str:
    """The text of a solver file, or a SolverFileError naming it (unreadable, not text)."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise SolverFileError(
            f"not a text file (byte {exc.start} is not UTF-8)", str(path)
        ) from None
    except OSError as exc:
        raise SolverFileError(f"cannot read the file: {exc.strerror or exc}", str(path)) from None


def format_alpha(alpha: AlphaVectors) -> str:
    """The text of a `.alpha` file in pomdp-solve's layout (`%.25f` values, space after each)."""
    parts = []
    for action, vector in zip(alpha.actions, alpha.vectors, strict=True):
        parts.append(f"{int(action)}\n" + "".join(f"{v:.25f} " for v in vector) + "\n\n")
    return "".join(parts)


def write_alpha(path: str | os.PathLike[str], alpha: AlphaVectors) -> None:
    """Write a `.alpha` file in pomdp-solve's layout, atomically."""
    _io.write_text(path, format_alpha(alpha))


def index(token: str, source: str, line: int, raw: str, what: str) -> int:
    """A token as an index from 0 to `MAX_INDEX` (``what``: "action", "node", ...), or a
    SolverFileError at its place in the line."""
    column = raw.find(token) + 1
    try:
        value = int(token)
    except ValueError:
        raise SolverFileError(
            f"{what}: not an integer: {token[:40]!r}", source, line, column
        ) from None
    if not 0 <= value <= MAX_INDEX:
        raise SolverFileError(
            f"{what} {token[:40]} is out of range (0 to {MAX_INDEX})", source, line, column
        )
    return value


def _float(token: str, source: str, line: int, raw: str) -> float:
    """A token as a number, or a SolverFileError at its place in the line."""
    try:
        value = float(token)
    except ValueError:
        value = math.nan
        if token.strip("+-").lower() not in ("nan", "inf", "infinity"):
            raise SolverFileError(
                f"not a number: {token[:40]!r}", source, line, raw.find(token) + 1
            ) from None
    if not math.isfinite(value):
        raise SolverFileError(
            f"value {token[:40]} is not finite", source, line, raw.find(token) + 1
        )
    return value
