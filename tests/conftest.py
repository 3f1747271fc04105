"""Shared test fixtures: where the reference corpus and the built solver live."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOLVER = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"
SOLVER_ASAN = REPO / "vendor" / "pomdp-solve" / "build" / "pomdp-solve-asan"


def _shared_dir() -> Path:
    override = os.environ.get("ATEPOMDP_SHARED")
    return Path(override) if override else REPO.parent / "shared"


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """The original pomdp-solve's problems and outputs (shared/reference beside the repo)."""
    path = _shared_dir() / "reference"
    if not path.is_dir():
        pytest.fail(f"reference corpus not found at {path}; set ATEPOMDP_SHARED")
    return path


@pytest.fixture(scope="session")
def solver_binary() -> Path:
    """The vendored pomdp-solve; a missing build is a failure, not a skip."""
    if not SOLVER.is_file():
        pytest.fail(f"vendored solver not built at {SOLVER}; run `make setup`")
    return SOLVER


@pytest.fixture(scope="session")
def solver_binary_asan() -> Path:
    """The AddressSanitizer + UBSan build of the vendored solver."""
    if not SOLVER_ASAN.is_file():
        pytest.fail(f"sanitizer build not found at {SOLVER_ASAN}; run `make setup`")
    return SOLVER_ASAN
