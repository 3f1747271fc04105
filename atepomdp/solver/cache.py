"""An on-disk cache of solved models, so a model is solved once per content and options.

An entry is a folder named by its key, the sha256 of the `.POMDP` text, the options as run
and the identity of the binary (the sha256 of its bytes): the solver's `.alpha` / `.pg`
texts and a `run.json` with the run's facts (stdout, stderr, wall time), the key again and
the sha256 of each file. Nothing is trusted unchecked: an entry whose `run.json` cannot be
read, names another key or format, or whose files do not match their sha256 is a miss
(one `CacheWarning`), and the next `put` replaces it. An entry is built in a temporary
folder beside the entries and renamed into place, so a reader sees a whole entry or none,
and two processes solving the same model at once both succeed (the second rename loses,
its copy is dropped). The cache is best effort: a `put` that cannot write (a full disk, a
read-only folder) warns and stores nothing, and the caller keeps its result. Folder:
`SolutionCache(root)`, else $ATEPOMDP_CACHE, else ~/.cache/atepomdp.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from atepomdp import _io
from atepomdp._lifetime import temporary_folder
from atepomdp.errors import CacheWarning, SolverError
from atepomdp.solver.binary import binary_identity

ENV_CACHE = "ATEPOMDP_CACHE"
FORMAT = "atepomdp-solution-cache-2"  # bump when an entry's layout changes
META_NAME = "run.json"
_UNWRITABLE: set[Path] = set()  # cache folders this process could not write (warned once)


def default_root() -> Path:
    """$ATEPOMDP_CACHE, else ~/.cache/atepomdp."""
    override = os.environ.get(ENV_CACHE)
    return Path(override).expanduser() if override else Path.home() / ".cache" / "atepomdp"


def sha256_text(text: str) -> str:
    """The hex sha256 of a text's UTF-8 bytes."""
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class CacheEntry:
    """A stored solution: the solver's output texts by suffix, and the run's facts."""

    files: dict[str, str]
    meta: dict[str, Any]


class SolutionCache:
    """A folder of solved models keyed by model text, options and binary."""

    def __init__(self, root: str | os.PathLike[str] | None = None) -> None:
        self.root = Path(root).expanduser() if root is not None else default_root()

    def __repr__(self) -> str:
        """The folder."""
        return f"SolutionCache({str(self.root)!r})"

    @property
    def folder(self) -> Path:
        """Where the entries live (the cache root may hold other kinds of files)."""
        return self.root / "solutions"

    def key(self, pomdp_text: str, options: dict[str, Any], binary: str | os.PathLike[str]) -> str:
        """The entry name: sha256 over the format, the model text, the options, the binary."""
        digest = hashlib.sha256()
        for part in (
            FORMAT,
            pomdp_text,
            json.dumps(options, sort_keys=True, default=str),
            binary_identity(binary),
        ):
            digest.update(part.encode())
            digest.update(b"\0")
        return digest.hexdigest()

    def path(self, key: str) -> Path:
        """The folder of an entry."""
        return self.folder / key[:2] / key

    def get(self, key: str) -> CacheEntry | None:
        """The entry for key; None when there is none, or (with one `CacheWarning`) when
        it is damaged: unreadable, another key's, or a file not matching its sha256."""
        entry, damage = self._read(key)
        if damage:
            self.warn_damaged(key, damage)
        return entry

    def peek(self, key: str) -> CacheEntry | None:
        """The entry for key, or None when there is none or it is damaged, without a
        warning: for a caller that falls back to a `get` (which warns) when it is None."""
        return self._read(key)[0]

    def warn_damaged(self, key: str, damage: str) -> None:
        """The one warning for an entry that cannot be used: it is solved again."""
        warnings.warn(
            f"solution cache entry {self.path(key)} is damaged ({damage}): "
            "solving again and replacing it",
            CacheWarning,
            stacklevel=3,
        )

    def _read(self, key: str) -> tuple[CacheEntry | None, str]:
        """The entry and "", or None and what is wrong with it ("" when there is none)."""
        entry = self.path(key)
        if not entry.exists():
            return None, ""
        try:
            record = json.loads((entry / META_NAME).read_text())
        except FileNotFoundError:
            return None, f"no {META_NAME}"
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            return None, f"{META_NAME} cannot be read: {exc}"
        if not isinstance(record, dict) or record.get("format") != FORMAT:
            return None, f"{META_NAME} is not of the format {FORMAT}"
        if record.get("key") != key:
            return None, f"{META_NAME} names another key"
        hashes, meta = record.get("files"), record.get("run")
        if not isinstance(hashes, dict) or not isinstance(meta, dict) or not hashes:
            return None, f"{META_NAME} lists no files"
        files: dict[str, str] = {}
        for name, digest in sorted(hashes.items()):
            if not _plain_name(name):
                return None, f"{META_NAME} names a file {name!r}"
            try:
                text = (entry / name).read_text()
            except (OSError, UnicodeDecodeError) as exc:
                return None, f"file {name} cannot be read: {exc.__class__.__name__}"
            if sha256_text(text) != digest:
                return None, f"file {name} does not match its sha256"
            files[name] = text
        return CacheEntry(files, meta), ""

    def put(self, key: str, files: dict[str, str], meta: dict[str, Any]) -> Path | None:
        """Store an entry atomically; an entry already there (another process's) is kept,
        a damaged one replaced. Best effort: when the cache cannot be written, one
        `CacheWarning` and None."""
        for name in files:
            if not _plain_name(name):
                raise SolverError(f"not a cache file name: {name!r}")
        target = self.path(key)
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            with temporary_folder(prefix=f".{key[:12]}-", dir=target.parent) as staging:
                for name, text in files.items():
                    _io.write_text(staging / name, text, durable=False)  # checksummed
                record = {
                    "format": FORMAT,
                    "key": key,
                    "files": {name: sha256_text(text) for name, text in sorted(files.items())},
                    "run": meta,
                }
                _io.write_text(
                    staging / META_NAME,
                    json.dumps(record, indent=1, sort_keys=True),
                    durable=False,
                )
                try:
                    os.rename(staging, target)
                except OSError:
                    if self._read(key)[0] is None:  # a damaged leftover: replace it
                        if target.is_symlink() or not target.is_dir():
                            target.unlink(missing_ok=True)
                        shutil.rmtree(target, ignore_errors=True)
                        with contextlib.suppress(OSError):  # unless a racer just did
                            os.rename(staging, target)
        except OSError as exc:
            if self.root not in _UNWRITABLE:  # one warning per cache, not one per solve
                _UNWRITABLE.add(self.root)
                warnings.warn(
                    f"could not store the solution in the cache {self.root} "
                    f"({exc.strerror or exc}); results are used without it",
                    CacheWarning,
                    stacklevel=3,
                )
            return None
        return target

    def clear(self) -> None:
        """Remove every entry."""
        shutil.rmtree(self.folder, ignore_errors=True)


def _plain_name(name: object) -> bool:
    """A file name an entry may hold: no folder, not the record itself."""
    return (
        isinstance(name, str)
        and bool(name)
        and Path(name).name == name
        and name
        not in (
            META_NAME,
            ".",
            "..",
        )
    )
