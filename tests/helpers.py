"""Helpers shared by the tests: the command line run as a user runs it, and the project's
scripts loaded as modules."""

from __future__ import annotations

import contextlib
import importlib.util
import io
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
    separate: bool = False,
) -> subprocess.CompletedProcess[str]:
    """`atepomdp ARGS` as a user runs it; its exit status, stdout and stderr.

    By default in this process (fast: an exception escaping the command fails the test
    as the traceback a user would see); ``separate`` runs it in a process of its own,
    for real signals, worker processes and the interpreter's own exit.
    """
    if separate:
        return subprocess.run(
            [sys.executable, "-m", "atepomdp", *args],
            cwd=cwd,
            env={**os.environ, **(env or {})},
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    from atepomdp.cli import main

    out, err = io.StringIO(), io.StringIO()
    saved_env, saved_cwd = dict(os.environ), os.getcwd()
    code: int | str | None = 0
    try:
        os.environ.update(env or {})
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(args))
            except SystemExit as done:
                code = done.code
    finally:
        os.chdir(saved_cwd)
        os.environ.clear()
        os.environ.update(saved_env)
    status = code if isinstance(code, int) else (0 if code is None else 1)
    return subprocess.CompletedProcess(args, status, out.getvalue(), err.getvalue())


def load_script(name: str) -> ModuleType:
    """scripts/NAME.py as a module (its functions are tested, its main is not run)."""
    path = REPO / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"scripts_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module
