"""Stages run together keep their own progress and times, one stage after the other.

The main experiment and the cost sweep run in one pool (a bank's worker runs both), so
their configurations finish interleaved; each stage's progress must still start only
when the one before it has finished, count each configuration once, in its own stage,
and the stages' times must add up to the run's.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest

from atepomdp.experiment.grid import Configuration, experiment_grid
from atepomdp.experiment.reproduction import _Stages
from atepomdp.experiment.sweep import sweep_grid


def test_a_later_stages_configurations_wait_for_its_start() -> None:
    base = experiment_grid(["sample"], collision_cost=1)[2:5]  # robot teams
    sweep = sweep_grid(base, [0, 1, 2])[:4]
    assert not set(base) & set(sweep)
    events: list[tuple[str, str, bool]] = []

    def progress(stage: str, total: int) -> Callable[[Configuration, bool], None]:
        events.append(("start", stage, total > 0))
        return lambda config, cached: events.append((stage, config.key, cached))

    began = time.perf_counter()
    staged = _Stages([("experiments", base), ("cost sweep", sweep)], progress, began)
    # finished out of stage order: two of the sweep's before the base stage is done
    for config, cached in [(base[0], True), (sweep[1], False), (base[1], False)]:
        staged.done(config, cached)
    assert [e[0] for e in events] == ["start", "experiments", "experiments"]
    staged.done(sweep[0], False)
    staged.done(base[2], False)  # the base stage ends: the sweep's two are counted now
    for config in sweep[2:]:
        staged.done(config, False)
    expected = [
        ("start", "experiments", True),
        ("experiments", base[0].key, True),
        ("experiments", base[1].key, False),
        ("experiments", base[2].key, False),
        ("start", "cost sweep", True),
        ("cost sweep", sweep[1].key, False),
        ("cost sweep", sweep[0].key, False),
        ("cost sweep", sweep[2].key, False),
        ("cost sweep", sweep[3].key, False),
    ]
    assert events == expected
    now = time.perf_counter()
    seconds = staged.seconds(now)
    assert list(seconds) == ["experiments", "cost sweep"]
    assert min(seconds.values()) >= 0
    assert sum(seconds.values()) == pytest.approx(now - began, abs=1e-9)


def test_an_empty_stage_passes_at_once() -> None:
    sweep = sweep_grid(experiment_grid(["sample"], collision_cost=1)[2:3], [0, 1, 2])
    started: list[str] = []

    def progress(stage: str, total: int) -> Callable[[Configuration, bool], None]:
        started.append(stage)
        return lambda config, cached: None

    staged = _Stages([("experiments", []), ("cost sweep", sweep)], progress, 0.0)
    assert started == ["experiments", "cost sweep"]
    for config in sweep:
        staged.done(config, False)
    assert staged.left == [0, 0]
