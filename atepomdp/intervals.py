"""95% intervals of the studies' means and shares: one home, so every table and figure
that shows an interval computes it alike."""

from __future__ import annotations

import math

import pandas as pd

Z95 = 1.959964  # the normal quantile of a two-sided 95% interval


def mean_interval(values: pd.Series) -> tuple[float, float, float]:
    """Mean and its normal 95% interval (mean ± 1.96 standard errors; ddof 1)."""
    x = values.astype(float).dropna()
    if x.empty:
        return (math.nan, math.nan, math.nan)
    mean = float(x.mean())
    if len(x) < 2:
        return (mean, math.nan, math.nan)
    half = Z95 * float(x.std(ddof=1)) / math.sqrt(len(x))
    return (mean, mean - half, mean + half)


def wilson_interval(held: int, n: int) -> tuple[float, float]:
    """The Wilson 95% interval of a proportion held/n."""
    if n == 0:
        return (math.nan, math.nan)
    p = held / n
    denominator = 1 + Z95**2 / n
    centre = (p + Z95**2 / (2 * n)) / denominator
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))
