"""pomdp-solve's `.pg` text: a policy graph, one node a line.

Per node `node action  next_0 ... next_{k-1}`, where `-` (or `X`) marks an observation
that cannot follow that action; stored as `IMPOSSIBLE` (-1). Nodes, actions and
successors are indices from 0 to `MAX_INDEX`; anything else is a located `SolverFileError`.
"""

from __future__ import annotations

import os
import re
import warnings

import numpy as np

from atepomdp.errors import SolverFileError
from atepomdp.formats.alpha import MAX_INDEX, index, read_solver_text
from atepomdp.pomdp.policy import IMPOSSIBLE, PolicyGraphFile


def parse_pg(text: str, source: str = "<string>") -> PolicyGraphFile:
    """The rows of a `.pg` text; `source` names it in errors.

    A well-formed text is read at numpy's speed (`_parse_well_formed`); any other goes
    through the line-by-line reader, which locates what is wrong.
    """
    fast = _parse_well_formed(text)
    if fast is not None:
        return fast
    return _parse_located(text, source)


#: a whole `-` or `X` token: an observation that cannot follow the node's action
_IMPOSSIBLE_TOKEN = re.compile(r"(?<!\S)[-X](?!\S)")


def _parse_well_formed(text: str) -> PolicyGraphFile | None:
    """The rows of a text laid out as `parse_pg` wants, or None when it is not (the
    located reader then says why).

    Each impossible mark becomes -1 before numpy reads the integers, so a -1 in the
    table that is not one of them was a negative index in the text: refused.
    """
    marked, impossible = _IMPOSSIBLE_TOKEN.subn(str(IMPOSSIBLE), text)
    rows = [line for line in marked.splitlines() if line and not line.isspace()]
    if not rows:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            table = np.loadtxt(rows, dtype=np.int64, comments=None, ndmin=2)
    except (ValueError, OverflowError, TypeError, Warning):
        return None
    if table.shape[0] != len(rows) or table.shape[1] < 2:
        return None
    if table.min(initial=0) < IMPOSSIBLE or table.max(initial=0) > MAX_INDEX:
        return None
    if (table[:, :2] < 0).any() or int(np.count_nonzero(table == IMPOSSIBLE)) != impossible:
        return None
    return PolicyGraphFile(table[:, 0], table[:, 1], table[:, 2:])


def _parse_located(text: str, source: str) -> PolicyGraphFile:
    """`parse_pg` line by line: every problem a `SolverFileError` at its place."""
    rows: list[list[int]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        tokens = raw.split()
        if not tokens:
            continue
        if len(tokens) < 2:
            raise SolverFileError("expected `node action successors...`", source, number, 1)
        row = [
            index(tokens[0], source, number, raw, "node"),
            index(tokens[1], source, number, raw, "action"),
        ]
        for token in tokens[2:]:
            if token in ("-", "X"):
                row.append(IMPOSSIBLE)
            else:
                row.append(index(token, source, number, raw, "successor"))
        if rows and len(row) != len(rows[0]):
            raise SolverFileError(
                f"row has {len(row) - 2} successors, the first had {len(rows[0]) - 2}",
                source,
                number,
                1,
            )
        rows.append(row)
    if not rows:
        raise SolverFileError("no policy-graph rows", source, 1, 1)
    table = np.array(rows, dtype=np.int64)
    return PolicyGraphFile(table[:, 0], table[:, 1], table[:, 2:])


def read_pg(path: str | os.PathLike[str]) -> PolicyGraphFile:
    """Read a `.pg` file (`parse_pg` of its text)."""
    return parse_pg(read_solver_text(path), source=str(path))
