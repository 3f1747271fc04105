"""Fixtures every test folder shares, and the optional reference suite.

Tests marked `reference` compare with the original pomdp-solve's outputs; without a
reference folder they are deselected, and one line at the end of the run says how to
enable them (see helpers.py for where the folder is looked for). Tests marked `browser`
drive the play page in a headless Chromium; without Debian's chromium and
chromium-driver (or selenium) they are deselected the same way, with one line.

No test reads or writes the user's solver cache: the whole run has a cache folder of its
own (for what module and session fixtures solve), and each test another, empty one
(`isolated_cache`); tests that share solves keep a cache folder of their own.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple

import pytest
from helpers import (
    REFERENCE,
    REFERENCE_BESIDE,
    REFERENCE_ENV,
    SOLVER,
    SOLVER_ASAN,
    problem,
    shipped_behaviours,
)

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.behaviours import Behaviours
from atepomdp.formats.pomdp_write import write_pomdp
from atepomdp.layouts.parser import Layout

_LEFT_OUT = pytest.StashKey[int]()
_NO_BROWSER = pytest.StashKey[int]()


def browser_missing() -> str | None:
    """Why the `browser` tests cannot run here (None when they can)."""
    import importlib.util
    import shutil

    missing = [name for name in ("chromium", "chromedriver") if shutil.which(name) is None]
    if importlib.util.find_spec("selenium") is None:
        missing.append("the selenium package")
    return ", ".join(missing) or None


def pytest_configure(config: pytest.Config) -> None:
    """A named reference folder that is not there is a mistake, not a reason to skip."""
    if REFERENCE is not None and not REFERENCE.is_dir():
        raise pytest.UsageError(f"${REFERENCE_ENV}={REFERENCE} is not a folder")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Without a reference folder, leave out the tests marked `reference`; without a
    browser, those marked `browser`."""
    if browser_missing() is not None:
        browser = [item for item in items if item.get_closest_marker("browser") is not None]
        config.stash[_NO_BROWSER] = len(browser)
        if browser:
            config.hook.pytest_deselected(items=browser)
            items[:] = [item for item in items if item.get_closest_marker("browser") is None]
    if REFERENCE is not None:
        return
    kept = [item for item in items if item.get_closest_marker("reference") is None]
    left_out = [item for item in items if item.get_closest_marker("reference") is not None]
    config.stash[_LEFT_OUT] = len(left_out)
    if left_out:
        config.hook.pytest_deselected(items=left_out)
        items[:] = kept


def _how_many(left_out: int | None) -> str:
    """`` (N tests)`` for a count of left-out tests; nothing when this process did not
    collect them (under pytest -n the workers collect, and the count stays theirs)."""
    if left_out is None:
        return ""
    return f" ({left_out} test{'' if left_out == 1 else 's'})"


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    """One line on the reference suite: where it ran from, or why it did not run; one on
    the browser tests when they could not run."""
    missing = browser_missing()
    if missing is not None:
        left = config.stash.get(_NO_BROWSER, None)
        terminalreporter.write_line(
            f"browser tests skipped{_how_many(left)}: no {missing}; "
            "apt-get install chromium chromium-driver (and pip install selenium) to run them"
        )
    if REFERENCE is not None:
        terminalreporter.write_line(f"reference suite: on, comparing with {REFERENCE}")
        return
    left_out = config.stash.get(_LEFT_OUT, None)
    terminalreporter.write_line(
        f"reference suite skipped{_how_many(left_out)}: no reference folder at "
        f"{REFERENCE_BESIDE}; set {REFERENCE_ENV}=DIR (the original pomdp-solve's problems "
        "and outputs) to run it"
    )


# --------------------------------------------------------------------------- the solver cache


@pytest.fixture(scope="session", autouse=True)
def _run_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """$ATEPOMDP_CACHE for the whole run, set before any other fixture, so what session and
    module fixtures solve never reaches ~/.cache/atepomdp."""
    folder = tmp_path_factory.mktemp("run-cache")
    patch = pytest.MonkeyPatch()
    patch.setenv("ATEPOMDP_CACHE", str(folder))
    yield folder
    patch.undo()


@pytest.fixture(autouse=True)
def isolated_cache(
    tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> Path:
    """Each test's own empty solver cache folder, as $ATEPOMDP_CACHE (outside `tmp_path`,
    which stays the test's alone)."""
    folder = tmp_path_factory.mktemp("cache")
    monkeypatch.setenv("ATEPOMDP_CACHE", str(folder))
    return folder


# --------------------------------------------------------------------------- the solver


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """The original pomdp-solve's problems and outputs (only `reference` tests use it)."""
    if REFERENCE is None:
        pytest.fail(f"a `reference` test ran without a reference folder; set {REFERENCE_ENV}")
    return REFERENCE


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


@pytest.fixture(scope="session")
def tiger_solution(solver_binary: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The vendored solver's converged solution of our tiger problem (discount 0.75):
    the prefix of its `tiger.alpha` and `tiger.pg`, written once per run."""
    folder = tmp_path_factory.mktemp("tiger-solution")
    prefix = folder / "tiger"
    done = subprocess.run(
        [str(solver_binary), "-pomdp", str(problem("tiger")), "-o", str(prefix)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=folder,
    )
    assert done.returncode == 0 and "[Converged" in done.stdout, done.stdout + done.stderr
    return prefix


#: The start of every fake pomdp-solve: its arguments as `args` and `opts` (flag -> value),
#: and `answer()`, which writes the vendored solver's converged tiger solution at `-o`.
FAKE_SOLVER_START = """#!{python}
import json, os, shutil, signal, sys, time
args = sys.argv[1:]
opts = dict(zip(args[::2], args[1::2]))
def answer():
    shutil.copy(os.environ["FAKE_ALPHA"], opts["-o"] + ".alpha")
    shutil.copy(os.environ["FAKE_PG"], opts["-o"] + ".pg")
"""


@pytest.fixture
def fake_solver(
    tmp_path: Path, tiger_solution: Path, monkeypatch: pytest.MonkeyPatch
) -> Callable[..., Path]:
    """``fake_solver(body, path=None)`` writes a fake pomdp-solve: a Python program that runs
    `FAKE_SOLVER_START` then ``body`` (which says how it behaves: what it prints, whether
    it calls ``answer()``). It is written at ``path`` (default: tmp_path/fake-pomdp-solve;
    writing it again changes the binary), and $ATEPOMDP_POMDP_SOLVE is cleared so nothing
    else is run by mistake."""
    monkeypatch.setenv("FAKE_ALPHA", f"{tiger_solution}.alpha")
    monkeypatch.setenv("FAKE_PG", f"{tiger_solution}.pg")
    monkeypatch.delenv("ATEPOMDP_POMDP_SOLVE", raising=False)

    def write(body: str, path: Path | None = None) -> Path:
        binary = path if path is not None else tmp_path / "fake-pomdp-solve"
        binary.parent.mkdir(parents=True, exist_ok=True)
        binary.write_text(FAKE_SOLVER_START.format(python=sys.executable) + body)
        binary.chmod(0o755)
        return binary

    return write


# --------------------------------------------------------------------------- Sample


class Sample(NamedTuple):
    """The Sample layout (the dissertation's running example) and its learned behaviours."""

    layout: Layout
    behaviours: Behaviours


@pytest.fixture(scope="session")
def sample() -> Sample:
    """The Sample layout and its learned behaviours, learned once per run."""
    return Sample(layouts.load("sample"), shipped_behaviours("sample"))


@pytest.fixture(scope="session")
def sample_ate_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The Sample layout's ATE model (perspective H, variant D, γ = 1: 25 states, the four
    trajectories L L U U, R R U U, L L D D, R R D D) as a `.POMDP` file."""
    path = tmp_path_factory.mktemp("ate") / "sample-D-H.POMDP"
    model = build_ate_model(shipped_behaviours("sample"), "H", "D")
    write_pomdp(model.pomdp, path)
    return path
