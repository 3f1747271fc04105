"""The 95% intervals against textbook values and scipy."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from scipy import stats

from atepomdp.intervals import mean_interval, wilson_interval


@pytest.mark.parametrize(
    ("held", "n", "low", "high"),
    [
        (5, 10, 0.2366, 0.7634),
        (0, 10, 0.0, 0.2775),
        (10, 10, 0.7225, 1.0),
        (81, 263, 0.2553, 0.3662),
    ],
)
def test_wilson_interval_textbook_values(held, n, low, high):
    assert wilson_interval(held, n) == pytest.approx((low, high), abs=5e-4)


def test_mean_interval_is_the_normal_interval_of_the_mean():
    values = pd.Series([3.0, 7.5, 1.25, 9.0, 4.0, 6.5])
    mean, low, high = mean_interval(values)
    half = stats.norm.ppf(0.975) * stats.sem(values)
    assert (mean, low, high) == pytest.approx((values.mean(), mean - half, mean + half))
    assert math.isnan(mean_interval(pd.Series([2.0]))[1])
