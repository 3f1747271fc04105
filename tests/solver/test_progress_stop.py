"""A progress callback that raises stops the pomdp-solve run at once.

A fake solver that prints one epoch and then would run for a minute shows the plumbing
(the exception comes back within seconds and the process is gone); the vendored solver
on a model whose sets grow fast shows that a stopped run leaves no process, no scratch
folder and nothing in the cache.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import pytest
from helpers import alive, children_named

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.behaviours import learn_behaviours
from atepomdp.errors import SolveStopped
from atepomdp.pomdp.examples import tiger
from atepomdp.solver.cache import SolutionCache
from atepomdp.solver.pomdpsolve import PomdpSolve
from atepomdp.solver.process import EpochStat

SLOW = """#!{python}
import os, sys, time
if "-h" in sys.argv:
    print("Usage: pomdp-solve -pomdp FILE -o PREFIX -method M")
    sys.exit(1)
open(os.environ["FAKE_PID"], "w").write(str(os.getpid()))
print("Epoch: 1...3 vectors in 0.00 secs. (0.00 total) (err=inf)", flush=True)
time.sleep(60)
print("Epoch: 2...9 vectors in 60.00 secs. (60.00 total) (err=inf)", flush=True)
"""


def _stop(stat: EpochStat) -> None:
    raise SolveStopped(f"seen epoch {stat.epoch}")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_raising_callback_kills_the_run_at_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fake = tmp_path / "slow-pomdp-solve"
    fake.write_text(SLOW.format(python=sys.executable))
    fake.chmod(0o755)
    monkeypatch.setenv("FAKE_PID", str(tmp_path / "pid"))
    solver = PomdpSolve("incprune", horizon=5, binary=fake, cache=None)
    began = time.perf_counter()
    with pytest.raises(SolveStopped, match="seen epoch 1"):
        solver.solve(tiger(), progress=_stop)
    assert time.perf_counter() - began < 20  # not the fake's 60 s
    pid = int((tmp_path / "pid").read_text())
    assert not alive(pid)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_stopped_exact_solve_leaves_no_files_and_no_process(
    tmp_path: Path, solver_binary: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    layout = layouts.load("6x6")
    model = build_ate_model(learn_behaviours(layout), "H", "D")  # 6, 437, 4469, ... vectors
    cache = SolutionCache(tmp_path / "cache")
    scratch = tmp_path / "scratch"  # where the run's temporary folder is made
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    seen: list[EpochStat] = []
    running: list[int] = []

    def stop_at_two(stat: EpochStat) -> None:
        seen.append(stat)
        running.extend(children_named("pomdp-solve"))
        if stat.epoch == 2:
            assert any(scratch.iterdir())  # the run's folder is there while it runs
            raise SolveStopped("enough")

    solver = PomdpSolve("incprune", horizon=model.horizon, cache=cache, controller=False)
    with pytest.raises(SolveStopped):
        solver.solve(model.pomdp, progress=stop_at_two)
    assert [s.epoch for s in seen] == [1, 2]
    assert running  # the solver was seen running, and is gone now
    assert not [pid for pid in set(running) if alive(pid)]
    assert not children_named("pomdp-solve")
    assert not any(scratch.iterdir())  # its folder is removed
    assert not cache.folder.exists() or not any(cache.folder.iterdir())  # nothing cached
