"""The bridge to pomdp-solve: its output files, the solver object, the cache."""

from __future__ import annotations
