"""Which pomdp-solve runs, and what it says it can do.

The binary is the vendored build unless `binary=` or `ATEPOMDP_POMDP_SOLVE` names another
(the original pomdp-solve 5.x works too). What a binary offers is read from its `-h` text
(memoised per file version): the methods it implements and the extensions it has
(`-fg_beliefs`, `-time_limit_output`). Its identity, for the solution cache, is the sha256
of its bytes.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
from pathlib import Path

from atepomdp._lifetime import temporary_folder
from atepomdp.errors import SolverError

ENV_BINARY = "ATEPOMDP_POMDP_SOLVE"
VENDORED_BINARY = (
    Path(__file__).resolve().parents[2] / "vendor" / "pomdp-solve" / "build" / "pomdp-solve"
)

#: pomdp-solve 5.5's methods: what `PomdpSolve` accepts; a binary may implement fewer
KNOWN_METHODS = ("incprune", "enum", "witness", "twopass", "linsup", "grid", "mcgs")
#: the methods the vendored build implements (a test holds this to its `-h`)
METHODS = ("incprune", "enum", "grid")

_METHOD_LINE = re.compile(r"(?<![\w-])-method\b[^\n]*")  # the -h line that lists methods
_HELP_CACHE: dict[tuple[str, int, int], str] = {}
_BINARY_IDS: dict[tuple[str, int, int], str] = {}


def find_binary(binary: str | os.PathLike[str] | None = None) -> Path:
    """The pomdp-solve to run: `binary` (a path or a name on PATH), else $ATEPOMDP_POMDP_SOLVE,
    else the vendored build; SolverError saying how to get one when it is not there."""
    if binary is not None:
        source, candidate = "the given binary", os.fspath(binary)
    elif os.environ.get(ENV_BINARY):
        source, candidate = f"${ENV_BINARY}", os.environ[ENV_BINARY]
    else:
        source, candidate = "the vendored build", os.fspath(VENDORED_BINARY)
    path = Path(candidate).expanduser()
    if os.sep not in candidate and not path.is_file():
        found = shutil.which(candidate)
        path = Path(found) if found else path
    if not path.is_file():
        hint = (
            "build it with `make solver`"
            if source == "the vendored build"
            else f"or unset {ENV_BINARY} to use the vendored build"
        )
        raise SolverError(f"pomdp-solve not found: {source} {candidate} does not exist ({hint})")
    if not os.access(path, os.X_OK):
        raise SolverError(f"pomdp-solve at {path} is not executable")
    return path.resolve()


def binary_help(binary: Path) -> str:
    """The binary's `-h` text (both stdout and stderr), memoised per file version."""
    st = binary.stat()
    key = (str(binary), st.st_mtime_ns, st.st_size)
    if key not in _HELP_CACHE:
        # in a scratch folder: the original may leave files where it runs
        with temporary_folder(prefix="atepomdp-help-") as folder:
            try:
                done = subprocess.run(
                    [str(binary), "-h"],
                    capture_output=True,
                    text=True,
                    timeout=30,
                    cwd=folder,
                    stdin=subprocess.DEVNULL,
                    errors="replace",
                )
            except (OSError, subprocess.TimeoutExpired) as exc:
                raise SolverError(f"could not run {binary} -h: {exc}") from None
        _HELP_CACHE[key] = done.stdout + done.stderr
    return _HELP_CACHE[key]


def has_option(binary: Path, option: str) -> bool:
    """Whether the binary's `-h` lists `-OPTION` (e.g. ``fg_beliefs``)."""
    return re.search(rf"(?<![\w-])-{re.escape(option)}\b", binary_help(binary)) is not None


def implemented_methods(binary: Path) -> tuple[str, ...]:
    """The methods a binary implements, as the `-method` line of its -h lists them; all of
    pomdp-solve's when the line names none (a help text laid out differently)."""
    line = _METHOD_LINE.search(binary_help(binary))
    words = set(re.findall(r"[a-z]+", line.group(0))) if line else set()
    offered = tuple(m for m in KNOWN_METHODS if m in words)
    return offered or KNOWN_METHODS


def binary_identity(binary: str | os.PathLike[str]) -> str:
    """The sha256 of a binary's bytes (memoised per path, mtime and size): a rebuilt solver
    with different code gets new cache keys, a touched but identical one does not."""
    path = Path(binary)
    st = path.stat()
    memo = (str(path.resolve()), st.st_mtime_ns, st.st_size)
    if memo not in _BINARY_IDS:
        digest = hashlib.sha256()
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
        _BINARY_IDS[memo] = digest.hexdigest()
    return _BINARY_IDS[memo]
