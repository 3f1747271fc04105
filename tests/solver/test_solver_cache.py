"""The on-disk solution cache: hits skip the solver, any change of model, options or binary
misses, entries appear whole or not at all, and racing writers leave one whole entry."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import numpy as np
import pytest
from helpers import problem

from atepomdp.errors import AtepomdpError, CacheWarning, SolverTimeLimit
from atepomdp.solver.cache import SolutionCache, default_root
from atepomdp.solver.pomdpsolve import PomdpSolve

#: A fake pomdp-solve that counts its runs in $FAKE_COUNT, prints $FAKE_SAY and answers
#: with the vendored solver's converged tiger solution; the last line is its version.
FAKE = """if args == ["-h"]:  # the bridge asking for its options: no run
    sys.exit(print("Usage: fake-pomdp-solve -pomdp FILE"))
with open(os.environ["FAKE_COUNT"], "a") as count:
    count.write("run\\n")
print("Epoch: 1...9 vectors in 0.01 secs. (0.01 total) (err=inf)")
if os.environ.get("FAKE_SAY"):
    print(os.environ["FAKE_SAY"])
answer()
# {version}
"""


@pytest.fixture
def fake(fake_solver, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fake pomdp-solve that counts its runs and answers with the vendored solver's
    converged tiger files."""
    monkeypatch.setenv("FAKE_COUNT", str(tmp_path / "runs"))
    monkeypatch.delenv("FAKE_SAY", raising=False)
    return fake_solver(FAKE.format(version="v1"), tmp_path / "bin" / "pomdp-solve")


def runs(fake: Path) -> int:
    """How many times the fake solver ran."""
    count = fake.parent.parent / "runs"
    return len(count.read_text().splitlines()) if count.exists() else 0


def model() -> Path:
    """Our tiger problem."""
    return problem("tiger")


def test_second_solve_is_a_hit(fake: Path, tmp_path: Path) -> None:
    store = SolutionCache(tmp_path / "cache")
    first = PomdpSolve(binary=fake, cache=store, horizon=4).solve(model())
    second = PomdpSolve(binary=fake, cache=store, horizon=4).solve(model())
    assert runs(fake) == 1
    assert not first.cached and second.cached
    np.testing.assert_array_equal(second.policy.vectors, first.policy.vectors)
    assert second.files == first.files
    assert second.epochs == first.epochs
    assert second.stdout == first.stdout and second.wall_time == first.wall_time
    assert second.policy.action_names == ["listen", "open-left", "open-right"]


def test_changes_of_options_model_or_binary_miss(fake: Path, fake_solver, tmp_path: Path) -> None:
    store = tmp_path / "cache"
    PomdpSolve(binary=fake, cache=store, horizon=4).solve(model())
    PomdpSolve(binary=fake, cache=store, horizon=5).solve(model())
    assert runs(fake) == 2
    PomdpSolve(binary=fake, cache=store, horizon=5, epsilon=1e-3).solve(model())
    assert runs(fake) == 3
    edited = tmp_path / "tiger-edited.POMDP"
    edited.write_text(model().read_text() + "\n# a comment changes the text\n")
    PomdpSolve(binary=fake, cache=store, horizon=5).solve(edited)
    assert runs(fake) == 4
    # touching the binary without changing it keeps the entries
    fake.write_text(fake.read_text())
    PomdpSolve(binary=fake, cache=store, horizon=5).solve(edited)
    assert runs(fake) == 4
    # a rebuilt binary with other bytes does not
    fake_solver(FAKE.format(version="v2"), fake)
    PomdpSolve(binary=fake, cache=store, horizon=5).solve(edited)
    assert runs(fake) == 5


def test_terminal_values_are_keyed_by_content(fake: Path, tmp_path: Path) -> None:
    store = tmp_path / "cache"
    terminal = tmp_path / "t.alpha"
    terminal.write_text("0\n1.0 2.0 \n\n")
    PomdpSolve(binary=fake, cache=store, terminal_values=terminal).solve(model())
    terminal.write_text("0\n1.0 3.0 \n\n")
    PomdpSolve(binary=fake, cache=store, terminal_values=terminal).solve(model())
    assert runs(fake) == 2


def test_time_limited_runs_are_not_kept(
    fake: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(  # what the vendored solver says
        "FAKE_SAY",
        "[Time limit of 5 secs. reached: the solution is that of the last finished epoch, 1.]",
    )
    store = tmp_path / "cache"
    solver = PomdpSolve(binary=fake, cache=store, time_limit=5)
    assert solver.solve(model()).time_limited
    solver.solve(model())
    assert runs(fake) == 2


def test_a_time_limited_run_need_not_be_read(
    fake: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """keep_time_limited=False: the run's partial result is not read (here it could not
    be: the fake writes a file no reader accepts) and nothing is cached."""
    monkeypatch.setenv(
        "FAKE_SAY",
        "[Time limit of 5 secs. reached: the solution is that of the last finished epoch, 1.]",
    )
    garbage = tmp_path / "garbage.alpha"
    garbage.write_text("not an alpha file\n")
    monkeypatch.setenv("FAKE_ALPHA", str(garbage))
    store = tmp_path / "cache"
    solver = PomdpSolve(binary=fake, cache=store, time_limit=5)
    with pytest.raises(SolverTimeLimit, match="5 s time limit") as caught:
        solver.solve(model(), keep_time_limited=False)
    assert caught.value.wall_time >= 0
    with pytest.raises(AtepomdpError) as read:  # kept, it is read and refused
        solver.solve(model())
    assert not isinstance(read.value, SolverTimeLimit)
    assert runs(fake) == 2


def test_a_finished_run_serves_any_time_limit(fake: Path, tmp_path: Path) -> None:
    store = tmp_path / "cache"
    assert not PomdpSolve(binary=fake, cache=store, time_limit=5).solve(model()).time_limited
    assert PomdpSolve(binary=fake, cache=store, time_limit=100).solve(model()).cached
    assert PomdpSolve(binary=fake, cache=store).solve(model()).cached
    assert runs(fake) == 1


def test_broken_entry_is_a_miss_and_is_repaired(fake: Path, tmp_path: Path) -> None:
    store = SolutionCache(tmp_path / "cache")
    PomdpSolve(binary=fake, cache=store).solve(model())
    (entry,) = [p for p in store.folder.glob("*/*") if p.is_dir()]
    (entry / "alpha").unlink()
    with pytest.warns(CacheWarning, match="is damaged .*solving again and replacing it"):
        again = PomdpSolve(binary=fake, cache=store).solve(model())
    assert runs(fake) == 2 and not again.cached
    assert (entry / "alpha").is_file()
    assert PomdpSolve(binary=fake, cache=store).solve(model()).cached
    leftovers = [p.name for p in store.folder.glob("*/.*")]
    assert leftovers == []


def test_cache_folder_from_the_environment(
    fake: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "envcache"))
    assert default_root() == tmp_path / "envcache"
    PomdpSolve(binary=fake, cache=True).solve(model())
    assert list((tmp_path / "envcache" / "solutions").glob("*/*/run.json"))
    monkeypatch.delenv("ATEPOMDP_CACHE")
    assert default_root() == Path.home() / ".cache" / "atepomdp"


def test_no_cache_by_default(fake: Path) -> None:
    solver = PomdpSolve(binary=fake)
    assert solver.cache is None
    solver.solve(model())
    solver.solve(model())
    assert runs(fake) == 2


def _racer(root: str, key: str, tag: str) -> None:
    """Store the same key many times, each entry internally consistent."""
    store = SolutionCache(root)
    for i in range(40):
        text = f"{tag}-{i}\n" * 200
        store.put(key, {"alpha": text, "pg": text}, {"tag": tag, "i": i})


def test_racing_writers_leave_one_whole_entry(tmp_path: Path) -> None:
    key = "ab" + "0" * 62
    context = multiprocessing.get_context("fork")
    racers = [context.Process(target=_racer, args=(str(tmp_path), key, tag)) for tag in ("p", "q")]
    for racer in racers:
        racer.start()
    for racer in racers:
        racer.join(timeout=60)
    assert [racer.exitcode for racer in racers] == [0, 0]
    entry = SolutionCache(tmp_path).get(key)
    assert entry is not None
    expected = f"{entry.meta['tag']}-{entry.meta['i']}\n" * 200
    assert entry.files == {"alpha": expected, "pg": expected}
    assert [p.name for p in (tmp_path / "solutions" / "ab").iterdir()] == [key]
