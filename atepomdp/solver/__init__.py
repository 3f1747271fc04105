"""The bridge to pomdp-solve: `binary` (which one runs, what it offers), `options` (checked
and put on the command line), `process` (one run in a scratch folder), `pomdpsolve` (the
`PomdpSolve` value and its `solve`), `cache` (solutions kept on disk)."""

from __future__ import annotations
