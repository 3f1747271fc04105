"""Cassandra `.POMDP` files: read the full grammar pomdp-solve reads, write readable files.

`read_pomdp(path)` / `parse_pomdp(text)` give a `TabularPOMDP`; `write_pomdp(model, path)`
(atomic) and `format_pomdp(model)` go the other way. Errors are `PomdpSyntaxError`
with file, line and column.
"""

from __future__ import annotations

from atepomdp.pomdpfile.reader import PomdpSyntaxError, parse_pomdp, read_pomdp
from atepomdp.pomdpfile.writer import format_pomdp, write_pomdp

__all__ = ["PomdpSyntaxError", "format_pomdp", "parse_pomdp", "read_pomdp", "write_pomdp"]
