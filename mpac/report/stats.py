"""The one interval estimate the reports use: a percentile bootstrap of the mean over seeds.

Seeds are the unit of replication (the paper: "an average of 10 independent runs"), so every
interval resamples whole runs. The resampling RNG is fixed, so a table rebuilt from the same runs is
byte-for-byte the same.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

N_BOOT = 10_000
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    """Mean over ``n`` seeds with a bootstrap interval; the bounds are NaN when n < 2."""

    mean: float
    low: float
    high: float
    n: int

    @property
    def has_interval(self) -> bool:
        return self.n >= 2 and not math.isnan(self.low)


def bootstrap_ci(
    values: Sequence[float] | np.ndarray,
    confidence: float = CONFIDENCE,
    n_boot: int = N_BOOT,
    seed: int = 0,
) -> Estimate:
    """Mean of ``values`` and the percentile bootstrap interval of the mean (NaNs are dropped).

    With fewer than two values there is nothing to resample: the bounds are NaN, so a table shows
    the lone value with n=1 rather than an interval of zero width.
    """
    x = np.asarray(values, dtype=np.float64)
    x = x[~np.isnan(x)]
    n = len(x)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    mean = float(x.mean())
    if n < 2:
        return Estimate(mean, math.nan, math.nan, n)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, n, size=(n_boot, n))].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha])
    return Estimate(mean, float(low), float(high), n)


def bootstrap_curve(
    matrix: np.ndarray,
    confidence: float = CONFIDENCE,
    n_boot: int = N_BOOT,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-column mean and bootstrap interval of a (seeds x points) matrix (NaN = no value).

    Returns ``mean, low, high, n`` arrays over the points; columns with fewer than two values
    get NaN bounds, as :func:`bootstrap_ci`.
    """
    columns = [bootstrap_ci(matrix[:, j], confidence, n_boot, seed) for j in range(matrix.shape[1])]
    return (
        np.array([c.mean for c in columns]),
        np.array([c.low for c in columns]),
        np.array([c.high for c in columns]),
        np.array([c.n for c in columns]),
    )
