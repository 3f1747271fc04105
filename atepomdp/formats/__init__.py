"""Text in, text out: model files and the files pomdp-solve reads and writes.

Cassandra `.POMDP` files: `read_pomdp(path)` / `parse_pomdp(text)` give a `TabularPOMDP`,
`write_pomdp(model, path)` (atomic) and `format_pomdp(model)` go the other way; errors are
`PomdpSyntaxError` with file, line and column. APPL/SARSOP's POMDPX: `pomdpx`.
`read_model(path)` and `write_model(model, path)` choose the model format by the file's
suffix (``.pomdp`` in any case, ``.pomdpx``); `FORMATS` lists them. The solver's `.alpha`
(value function) and `.pg` (policy graph): `parse_alpha` / `read_alpha` / `format_alpha` /
`write_alpha` and `parse_pg` / `read_pg`; errors are `SolverFileError`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from atepomdp.errors import FormatError
from atepomdp.formats.alpha import format_alpha, parse_alpha, read_alpha, write_alpha
from atepomdp.formats.pg import parse_pg, read_pg
from atepomdp.formats.pomdp_read import parse_pomdp, read_pomdp
from atepomdp.formats.pomdp_write import format_pomdp, write_pomdp

if TYPE_CHECKING:
    from atepomdp.pomdp.model import TabularPOMDP

__all__ = [
    "FORMATS",
    "format_alpha",
    "format_of",
    "format_pomdp",
    "parse_alpha",
    "parse_pg",
    "parse_pomdp",
    "read_alpha",
    "read_model",
    "read_pg",
    "read_pomdp",
    "write_alpha",
    "write_model",
    "write_pomdp",
]

#: suffix (lower case) -> model format name
FORMATS = {".pomdp": "pomdp", ".pomdpx": "pomdpx"}


def format_of(path: str | os.PathLike[str]) -> str:
    """The format of a model file by its suffix ('pomdp' or 'pomdpx'), or FormatError."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        known = ", ".join(FORMATS)
        raise FormatError(f"{path}: unknown model format {suffix or '(no suffix)'!r} ({known})")
    return FORMATS[suffix]


def read_model(path: str | os.PathLike[str]) -> TabularPOMDP:
    """Read a ``.POMDP`` or POMDPX file, by its suffix."""
    if format_of(path) == "pomdpx":
        from atepomdp.formats.pomdpx import read_pomdpx

        return read_pomdpx(path)
    return read_pomdp(path)


def write_model(model: TabularPOMDP, path: str | os.PathLike[str]) -> None:
    """Write a model as ``.POMDP`` or POMDPX, by the suffix of ``path`` (atomically)."""
    if format_of(path) == "pomdpx":
        from atepomdp.formats.pomdpx import write_pomdpx

        write_pomdpx(model, path)
        return
    write_pomdp(model, path)
