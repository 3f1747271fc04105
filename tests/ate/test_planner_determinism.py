"""The planner's exact-or-grid decision does not depend on the machine's speed or cache.

The same Sample and 6x6 models are planned twice, each time with an empty cache: once as
they are, once with the solver really slowed down (kept stopped most of the time) and
Python's clock running fifty times fast. A rule by wall time would decide differently for
the models near their budget; the forecast counts vectors, so the decisions, forecasts and
epoch counts must be the same, while the solver was really held stopped. A model the
rule stops is also sent to the grid when the cache already holds its full exact solution
(solved by someone else), with the same forecast.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import children_named

from atepomdp import layouts
from atepomdp.ate.build import build_ate_model
from atepomdp.ate.model import AteModel
from atepomdp.ate.planning import ExactOutcome, Planner
from atepomdp.behaviours import learn_behaviours
from atepomdp.solver.pomdpsolve import PomdpSolve

# it slows the solver it starts by signals and compares held time: alone on the machine
pytestmark = pytest.mark.serial


class Throttle:
    """Keeps this process's pomdp-solve children stopped most of the time (SIGSTOP for
    50 ms, SIGCONT for 2 ms, from a thread): a machine several times slower as the solver
    sees it. ``held`` counts the seconds during which it held at least one of them stopped.
    Run through `self_stopping`, every solver waits for the throttle before it starts, so
    none of them, however short, slips between two of its rounds."""

    def __init__(self) -> None:
        self.held = 0.0
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> Throttle:
        self._thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._done.set()
        self._thread.join()

    @staticmethod
    def _signal(pids: set[int], sig: signal.Signals) -> set[int]:
        """Send ``sig`` to each process; the ones still there."""
        alive = set()
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, sig)
                alive.add(pid)
        return alive

    def _run(self) -> None:
        known: set[int] = set()
        while not self._done.is_set():
            known = self._signal(known, signal.SIGSTOP)
            known |= self._signal(set(children_named("pomdp-solve")) - known, signal.SIGSTOP)
            stopped = time.monotonic()
            time.sleep(0.05)
            if known:
                self.held += time.monotonic() - stopped
            known = self._signal(known, signal.SIGCONT)
            time.sleep(0.002)
        self._signal(known, signal.SIGCONT)


def self_stopping(solver: Path, folder: Path) -> Path:
    """A `pomdp-solve` script that stops itself, then becomes ``solver``: it stays stopped
    until a `Throttle` finds it and lets it go."""
    script = folder / "pomdp-solve"
    script.write_text(f'#!/bin/sh\nkill -STOP $$\nexec "{solver}" "$@"\n')
    script.chmod(0o755)
    return script


#: a budget that lets several seconds of exact solves run, so that slowing them shows
BUDGET = 10.0


def models() -> list[AteModel]:
    """Every D model of Sample and 6x6 (the 6x6 ones grow fast), Sample's S models of the
    person's own perspective, and two 6x6 S models of about half a second."""
    chosen = []
    for name in ("sample", "6x6"):
        behaviours = learn_behaviours(layouts.load(name))
        for perspective in layouts.load(name).perspectives():
            chosen.append(build_ate_model(behaviours, perspective, "D"))
    behaviours = learn_behaviours(layouts.load("sample"))
    for tasks in (("A", "B", "C", "D"), ("A", "B"), ("C",)):
        chosen.append(build_ate_model(behaviours, "H", "S", tasks=tasks))
    behaviours = learn_behaviours(layouts.load("6x6"))
    for perspective, tasks in (("C", ("A", "B", "E")), ("D", ("A", "B", "E"))):
        chosen.append(build_ate_model(behaviours, perspective, "S", tasks=tasks))
    return chosen


def decide(planner: Planner) -> tuple[dict[str, tuple[str, ExactOutcome]], float]:
    """Plan every model: the method and the rule's outcome by model name, and the exact
    solves' seconds by the solver's own clock (its printed epoch times)."""
    out, seconds = {}, 0.0
    for model in models():
        planned = planner.plan(model)
        out[model.name] = (planned.method, planned.outcome)
        if planned.method == "incprune":
            seconds += sum(stat.seconds for stat in planned.solution.epochs)
    return out, seconds


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_decisions_are_the_same_on_a_slowed_machine(
    tmp_path: Path, solver_binary: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache-normal"))
    normal, normal_seconds = decide(Planner(budget=BUDGET))

    real_clock = time.perf_counter
    began = real_clock()
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache-slow"))
    monkeypatch.setenv("ATEPOMDP_POMDP_SOLVE", str(self_stopping(solver_binary, tmp_path)))
    with Throttle() as throttle:
        monkeypatch.setattr(time, "perf_counter", lambda: began + 50 * (real_clock() - began))
        slowed, slowed_seconds = decide(Planner(budget=BUDGET))
        monkeypatch.undo()

    assert {m for m, _ in normal.values()} == {"incprune", "grid"}  # both kinds decided
    for name, (method, outcome) in normal.items():
        slow_method, slow_outcome = slowed[name]
        assert slow_method == method, name
        assert slow_outcome.decision == outcome.decision, name
        assert slow_outcome.epochs == outcome.epochs, name
        assert slow_outcome.predicted == pytest.approx(outcome.predicted, rel=1e-12), name
    # the slowing was real: every solver waited for the throttle, at least one round each
    # (the solves' own times are printed, not compared: their printed epoch times, in
    # hundredths of a second, can all round to 0 on a fast machine)
    print(f"exact solves: {normal_seconds:.2f} s, slowed {slowed_seconds:.2f} s")
    print(f"solver held stopped for {throttle.held:.2f} s")
    assert throttle.held > 0.05 * len(slowed)


def test_a_cached_exact_solution_does_not_change_the_decision(
    tmp_path: Path, solver_binary: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ATEPOMDP_CACHE", str(tmp_path / "cache"))
    model = build_ate_model(learn_behaviours(layouts.load("sample")), "H", "D")
    fresh = Planner(budget=1.0).attempt(model)[1]
    assert fresh.decision == "grid"  # forecast at over 1 s: stopped after a few epochs
    # someone solves it exactly to the end, into the same cache
    PomdpSolve("incprune", horizon=model.horizon, controller=False).solve(model.pomdp)
    planned = Planner(budget=1.0).plan(model)
    assert planned.method == "grid"
    assert planned.outcome.decision == "grid"
    assert planned.outcome.epochs == fresh.epochs
    assert planned.outcome.predicted == pytest.approx(fresh.predicted, rel=1e-12)
