"""Where the test inputs live: the project's own problems and bad files under tests/data,
and, when one is found, the original pomdp-solve's reference corpus.

The reference corpus (the original pomdp-solve 5.5's problems and outputs) is not part of
the project. Tests marked `reference` compare with it; they run when it is found
($ATEPOMDP_REFERENCE, else ../shared/reference beside the clone) and are left out, with one
line saying so, when it is not (see conftest.py).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
PROBLEMS = DATA / "problems"  # written by atepomdp.examples; a test regenerates them
BAD_POMDP = DATA / "bad_pomdp"  # each file's first line: `# expect LINE:COL message-part`

REFERENCE_ENV = "ATEPOMDP_REFERENCE"
REFERENCE_BESIDE = REPO.parent / "shared" / "reference"


def find_reference() -> Path | None:
    """The reference folder: $ATEPOMDP_REFERENCE when set, else ../shared/reference if it
    exists, else None."""
    named = os.environ.get(REFERENCE_ENV)
    if named:
        return Path(named).expanduser()
    return REFERENCE_BESIDE if REFERENCE_BESIDE.is_dir() else None


REFERENCE = find_reference()


def reference_files(pattern: str) -> list[Path]:
    """The reference corpus's files matching a glob pattern (none when it is absent), for
    parametrising reference tests at import time."""
    return sorted(REFERENCE.glob(pattern)) if REFERENCE is not None else []


def problem(name: str) -> Path:
    """One of the project's own problem files, by name without `.POMDP`."""
    return PROBLEMS / f"{name}.POMDP"


def problem_files() -> list[Path]:
    """Every problem file of the project's own."""
    return sorted(PROBLEMS.glob("*.POMDP"))


def bad_files() -> list[Path]:
    """Every malformed file of the project's own."""
    return sorted(BAD_POMDP.glob("*.POMDP"))
