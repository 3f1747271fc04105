"""The solution cache trusts nothing unchecked: an edited, truncated, unreadable or
foreign entry is a miss (solved again, replaced, one warning), never used and never an
error; a cache that cannot be written warns and the result still lands."""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import problem

from atepomdp.errors import CacheWarning
from atepomdp.solver.cache import META_NAME, SolutionCache
from atepomdp.solver.pomdpsolve import PomdpSolve


def solve(store: SolutionCache, binary: Path):
    """Tiger at horizon 4 through the cache."""
    return PomdpSolve(horizon=4, binary=binary, cache=store).solve(problem("tiger"))


def only_entry(store: SolutionCache) -> Path:
    """The one entry folder of the cache."""
    (entry,) = [p for p in store.folder.glob("*/*") if p.is_dir()]
    return entry


def edit_alpha(entry: Path) -> None:
    """Multiply the first value of the stored .alpha by 10 (a plausible, wrong file)."""
    text = (entry / "alpha").read_text()
    lines = text.splitlines()
    values = lines[1].split()
    values[0] = repr(float(values[0]) * 10)
    lines[1] = " ".join(values)
    (entry / "alpha").write_text("\n".join(lines) + "\n")


DAMAGE = {
    "edited_alpha": edit_alpha,
    "truncated_alpha": lambda e: (e / "alpha").write_text((e / "alpha").read_text()[:40]),
    "binary_alpha": lambda e: (e / "alpha").write_bytes(b"\xff\xfe\x00junk"),
    "missing_alpha": lambda e: (e / "alpha").unlink(),
    "empty_record": lambda e: (e / META_NAME).write_text(""),
    "record_of_another_key": lambda e: (e / META_NAME).write_text(
        json.dumps({**json.loads((e / META_NAME).read_text()), "key": "0" * 64})
    ),
    "record_naming_a_path": lambda e: (e / META_NAME).write_text(
        json.dumps({**json.loads((e / META_NAME).read_text()), "files": {"../x": "0"}})
    ),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_entry_is_a_miss(damage: str, tmp_path: Path, solver_binary: Path) -> None:
    """The first solve stores tiger; the entry is damaged; the next solve warns once,
    solves again (the true vectors, not the edited ones) and replaces the entry, which
    the third solve then uses."""
    store = SolutionCache(tmp_path / "cache")
    first = solve(store, solver_binary)
    entry = only_entry(store)
    DAMAGE[damage](entry)
    with pytest.warns(CacheWarning, match="damaged") as said:
        again = solve(store, solver_binary)
    assert len(said) == 1
    assert not again.cached
    np.testing.assert_array_equal(again.policy.vectors, first.policy.vectors)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        third = solve(store, solver_binary)
    assert third.cached
    np.testing.assert_array_equal(third.policy.vectors, first.policy.vectors)
    assert [p.name for p in store.folder.glob("*/.*")] == []  # no staging folder left


def test_a_whole_entry_is_used(tmp_path: Path, solver_binary: Path) -> None:
    """An untouched entry is a hit, without a warning."""
    store = SolutionCache(tmp_path / "cache")
    solve(store, solver_binary)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert solve(store, solver_binary).cached


def test_a_read_only_cache_still_gives_the_result(tmp_path: Path, solver_binary: Path) -> None:
    """A cache folder that cannot be written: one warning, and the solution is returned
    (it once threw the result away)."""
    root = tmp_path / "cache"
    root.mkdir()
    root.chmod(0o500)
    if os.access(root, os.W_OK):  # a user who may write anywhere: /proc refuses even them
        root = Path("/proc/self/atepomdp-cache")
    try:
        with pytest.warns(CacheWarning, match="could not store"):
            solution = solve(SolutionCache(root), solver_binary)
        assert solution.n_vectors > 0
    finally:
        (tmp_path / "cache").chmod(0o700)


def test_a_cache_that_cannot_be_a_folder(tmp_path: Path, solver_binary: Path) -> None:
    """The cache root is a file (as a full or broken disk can leave it): the same."""
    root = tmp_path / "cache"
    root.write_text("not a folder")
    with pytest.warns(CacheWarning, match="could not store"):
        solution = solve(SolutionCache(root), solver_binary)
    assert solution.n_vectors > 0


def test_a_cached_file_is_named_for_what_it_is(tmp_path: Path, solver_binary: Path) -> None:
    """An entry whose files match their record but do not parse (stored so by another
    version): a miss whose warning names the model, not a scratch file that no longer
    exists."""
    store = SolutionCache(tmp_path / "cache")
    solve(store, solver_binary)
    entry = only_entry(store)
    record = json.loads((entry / META_NAME).read_text())
    (entry / "alpha").write_text("not an alpha file\n")
    record["files"]["alpha"] = hashlib.sha256(b"not an alpha file\n").hexdigest()
    (entry / META_NAME).write_text(json.dumps(record))
    with pytest.warns(CacheWarning) as said:
        assert not solve(store, solver_binary).cached
    message = str(said[0].message)
    assert "tiger.POMDP" in message and "out.alpha" not in message
    assert "atepomdp-solve-" not in message
