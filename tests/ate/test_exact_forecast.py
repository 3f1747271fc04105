"""The planner's forecast of an exact solve, on hand-made epoch sequences.

The forecast is arithmetic on vector counts, so its expectations are worked out by hand
from its documented definition (work of an epoch = vectors × states × actions; the growth
factor's logarithm shrinks by `GROWTH_DECAY` each epoch, set to one half here; every epoch
up to the horizon), not taken from the code.
"""

from __future__ import annotations

import math

import pytest

from atepomdp.ate import planning
from atepomdp.ate.planning import ExactForecast
from atepomdp.errors import SolveStopped
from atepomdp.solver.process import EpochStat

C = 1e-6  # seconds per unit of work in these tests


@pytest.fixture(autouse=True)
def halving_growth(monkeypatch: pytest.MonkeyPatch) -> None:
    """The hand-worked expectations take the growth's logarithm to halve each epoch."""
    monkeypatch.setattr(planning, "GROWTH_DECAY", 0.5)


def feed(forecast: ExactForecast, counts: list[int]) -> int | None:
    """Feed epoch counts until the forecast overruns; the epoch it overran after, or None."""
    for i, count in enumerate(counts, start=1):
        forecast.add(count)
        if forecast.overruns:
            return i
    return None


def test_work_counts_vectors_times_states_times_actions() -> None:
    assert planning.epoch_work(10, 5, 7) == 350.0
    assert planning.epoch_work(30, 1, 1) == 30.0


def test_a_steady_set_is_forecast_to_stay_the_same_size() -> None:
    # 10 states and 5 actions: 50 work per vector
    forecast = ExactForecast(states=10, actions=5, horizon=4, budget=1.0, seconds_per_work=C)
    forecast.add(5)
    forecast.add(5)  # no growth: epochs 3 and 4 are forecast at 5 vectors each
    assert forecast.spent_work == pytest.approx((5 + 5) * 50)
    assert forecast.remaining_work == pytest.approx((5 + 5) * 50)
    assert forecast.predicted_seconds == pytest.approx(1000 * C)


def test_growth_slows_by_the_square_root_each_epoch() -> None:
    forecast = ExactForecast(states=10, actions=5, horizon=4, budget=1.0, seconds_per_work=C)
    forecast.add(2)
    forecast.add(8)  # grew 4x: then 2x (16), then sqrt(2)x (22.6 -> 23)
    assert forecast.remaining_work == pytest.approx((16 + 23) * 50)
    assert forecast.predicted_seconds == pytest.approx((2 + 8 + 16 + 23) * 50 * C)


def test_fast_growth_is_stopped_early_for_the_grid() -> None:
    # 7x7-like D model: 40 states, 6 actions, horizon 12: 240 work per vector
    forecast = ExactForecast(states=40, actions=6, horizon=12, budget=0.5, seconds_per_work=1e-7)
    stopped = feed(forecast, [6, 150, 3600, 80000, 500000])
    # after epoch 1 (x6): 14.7, 27.4, ... 53 vectors, 347 in the 11 epochs left; with the
    # 6 done, 353 * 240 * 1e-7 = 0.0085 s: goes on. After epoch 2 (150 vectors, x25) the
    # next epochs grow x5, x2.24, x1.50, x1.22, ...: 750, 1677, 2508, 3067, ... 3738
    # vectors, 29783 in the 10 epochs left; with the 156 done, 29939 * 240 * 1e-7 = 0.7185 s
    assert stopped == 2
    assert forecast.predicted_seconds == pytest.approx(0.7185, abs=5e-5)
    assert forecast.peak_seconds >= forecast.predicted_seconds > 0.5


def test_a_set_that_levels_off_is_solved_exactly() -> None:
    forecast = ExactForecast(states=25, actions=5, horizon=11, budget=1.0, seconds_per_work=C)
    counts = [4, 20, 60, 120, 150, 160, 160, 160, 160, 160, 160]
    # the largest forecast is after epoch 4 (x2: 170, 202, 220, 230, 235, 237, 239 vectors,
    # 1533 in the 7 epochs left; with the 204 done, 1737 * 125 * 1e-6 = 0.2171 s), within
    # the budget
    assert feed(forecast, counts) is None
    # all of it done: the forecast is the work done, 1314 vectors of 125 work each
    assert forecast.remaining_work == 0.0
    assert forecast.predicted_seconds == pytest.approx(1314 * 125 * C)
    assert forecast.peak_seconds == pytest.approx(0.217125, abs=1e-6)


def test_an_epoch_that_changed_nothing_is_the_last() -> None:
    # fast growth, then the solver reports a set that did not change (err 0): it stops
    forecast = ExactForecast(states=20, actions=4, horizon=50, budget=0.1, seconds_per_work=C)
    forecast.add(10)
    forecast.add(90)
    assert forecast.overruns  # x9 and 48 epochs to go
    forecast.add(90, final=True)
    assert forecast.remaining_work == 0.0
    assert not forecast.overruns
    assert forecast.predicted_seconds == pytest.approx(190 * 80 * C)


def test_the_horizon_ends_the_forecast() -> None:
    forecast = ExactForecast(states=20, actions=3, horizon=2, budget=1e-9, seconds_per_work=1.0)
    forecast.add(3)
    assert forecast.overruns  # one epoch to go, and the budget is tiny
    forecast.add(30)
    assert forecast.remaining_work == 0.0 and not forecast.overruns  # nothing left to stop


def test_watch_stops_the_run_with_the_reason() -> None:
    forecast = ExactForecast(states=40, actions=6, horizon=12, budget=10.0, seconds_per_work=1e-7)
    forecast.watch(EpochStat(1, 6, 0.0, math.inf))
    with pytest.raises(SolveStopped, match=r"forecast [0-9.]+ s > 10 s after epoch 2"):
        forecast.watch(EpochStat(2, 20000, 0.0, math.inf))
    outcome = forecast.outcome(0.5)
    assert outcome.decision == "grid" and outcome.epochs == 2 and not outcome.miss
    assert outcome.predicted > 10.0


def test_a_solver_error_of_zero_on_the_callback_means_final() -> None:
    forecast = ExactForecast(states=40, actions=6, horizon=12, budget=10.0, seconds_per_work=1e-7)
    forecast.watch(EpochStat(1, 6, 0.0, math.inf))
    forecast.watch(EpochStat(2, 20000, 0.0, 0.0))  # the set stopped changing: no raise
    assert forecast.outcome(0.1).decision == "exact"
