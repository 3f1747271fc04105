"""Helpers shared by the tests: the command line run as a user runs it, and the project's
scripts loaded as modules."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

from corpus import REPO


def run_cli(
    args: list[str],
    *,
    cwd: Path | None = None,
    env: dict[str, str] | None = None,
    timeout: float = 300,
) -> subprocess.CompletedProcess[str]:
    """`atepomdp ARGS` in a process of its own (so exit statuses, signals and tracebacks
    are the real ones); stdout and stderr captured."""
    return subprocess.run(
        [sys.executable, "-m", "atepomdp", *args],
        cwd=cwd,
        env={**os.environ, **(env or {})},
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def load_script(name: str) -> ModuleType:
    """scripts/NAME.py as a module (its functions are tested, its main is not run)."""
    path = REPO / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"scripts_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module
