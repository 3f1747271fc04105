"""pomdp-solve's `.pg` text: a policy graph, one node a line.

Per node `node action  next_0 ... next_{k-1}`, where `-` (or `X`) marks an observation
that cannot follow that action; stored as `IMPOSSIBLE` (-1). Nodes, actions and
successors are indices from 0 to `MAX_INDEX`; anything else is a located `SolverFileError`.
"""

from __future__ import annotations

import os

import numpy as np

from atepomdp.errors import SolverFileError
from atepomdp.formats.alpha import index, read_solver_text
from atepomdp.pomdp.policy import IMPOSSIBLE, PolicyGraphFile


def parse_pg(text: str, source: str = "<string>") -> PolicyGraphFile:
    """The rows of a `.pg` text; `source` names it in errors."""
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
