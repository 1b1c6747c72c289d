"""The interval estimates of the reports: percentile bootstraps that resample whole runs, since
seeds are the unit of replication (the paper: "an average of 10 independent runs"). The RNG is
fixed, so a table rebuilt from the same runs is byte-for-byte the same.

The IQM and P(X > Y) are rliable's (Agarwal et al. 2021) point estimates. Its interval code
(``rliable.library``) is built on ``arch``, whose releases that rliable accepts (< 8) do not import
under pandas 3, so the stratified bootstrap is done here: runs are resampled within each task, as
rliable's ``StratifiedBootstrap`` does, vectorised so that a report stays cheap.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats as scipy_stats

N_BOOT = 10_000
Values = Sequence[float] | np.ndarray  # one value per run (or runs x tasks)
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


def _bootstrap(point: Callable[[], float], n: int,
               draw: Callable[[np.random.Generator], np.ndarray], seed: int) -> Estimate:
    """``point()`` and the percentile interval of the samples ``draw`` makes; NaN bounds below
    two runs (a lone value shows n=1, not an interval of zero width)."""
    if n < 2:
        return Estimate(point() if n else math.nan, math.nan, math.nan, n)
    alpha = (1.0 - CONFIDENCE) / 2.0
    low, high = np.quantile(draw(np.random.default_rng(seed)), [alpha, 1.0 - alpha])
    return Estimate(point(), float(low), float(high), n)


def _finite(values: Values) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64)
    return x[~np.isnan(x)]


def _of_runs(values: Values, statistic: Callable[..., Any], n_boot: int, seed: int) -> Estimate:
    """``statistic`` of ``values`` (NaNs dropped) and the percentile interval of it over runs
    resampled with replacement."""
    x = _finite(values)
    n = len(x)
    return _bootstrap(lambda: float(statistic(x)), n,
                      lambda rng: statistic(x[rng.integers(0, n, size=(n_boot, n))], axis=1),
                      seed)  # fmt: skip


def bootstrap_ci(values: Values, n_boot: int = N_BOOT, seed: int = 0) -> Estimate:
    """Mean of ``values`` (NaNs dropped) and the percentile bootstrap interval of the mean."""
    return _of_runs(values, np.mean, n_boot, seed)


def bootstrap_curve(matrix: np.ndarray) -> tuple[np.ndarray, ...]:
    """``mean, low, high, n`` over the columns of a (seeds x points) matrix, as :func:`bootstrap_ci`
    (NaN = no value)."""
    columns = [bootstrap_ci(matrix[:, j]) for j in range(matrix.shape[1])]
    return tuple(np.array([getattr(c, k) for c in columns]) for k in ("mean", "low", "high", "n"))


def _as_matrix(scores: Values) -> np.ndarray:
    """(runs x tasks); a 1-d array is one task. Runs with a NaN are dropped."""
    x = np.asarray(scores, dtype=np.float64)
    x = x[:, None] if x.ndim == 1 else x
    return x[~np.isnan(x).any(axis=1)]


def stratified_resample(x: np.ndarray, rng: np.random.Generator, n_boot: int) -> np.ndarray:
    """(n_boot x runs x tasks): runs drawn with replacement, independently for each task (the one
    stratified bootstrap of the reports, rliable's ``StratifiedBootstrap``)."""
    n, tasks = x.shape
    idx = rng.integers(0, n, size=(n_boot, n, tasks))
    return np.take_along_axis(np.broadcast_to(x, (n_boot, n, tasks)), idx, axis=1)


def iqm(scores: Values) -> float:
    """Interquartile mean over all runs and tasks (rliable.metrics.aggregate_iqm)."""
    from rliable import metrics

    return float(metrics.aggregate_iqm(_as_matrix(scores)))


def iqm_ci(scores: Values, n_boot: int = N_BOOT, seed: int = 0) -> Estimate:
    """IQM of ``scores`` (runs x tasks) with a stratified percentile bootstrap interval."""
    x = _as_matrix(scores)

    def draw(rng: np.random.Generator) -> np.ndarray:
        return scipy_stats.trim_mean(stratified_resample(x, rng, n_boot).reshape(n_boot, -1), 0.25,
                                     axis=1)  # fmt: skip

    return _bootstrap(lambda: iqm(x), x.shape[0], draw, seed)


def _poi(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 averaged over tasks, over the leading (bootstrap) axes."""
    greater = (x[..., :, None, :] > y[..., None, :, :]).mean(axis=(-3, -2))
    equal = (x[..., :, None, :] == y[..., None, :, :]).mean(axis=(-3, -2))
    return (greater + 0.5 * equal).mean(axis=-1)


def probability_of_improvement(x: Values, y: Values) -> float:
    """P(a run of X scores higher than a run of Y), averaged over tasks (rliable.metrics)."""
    from rliable import metrics

    return float(metrics.probability_of_improvement(_as_matrix(x), _as_matrix(y)))


def poi_ci(x: Values, y: Values, n_boot: int = N_BOOT, seed: int = 0) -> Estimate:
    """P(X > Y) with a stratified bootstrap interval; ``n`` is the smaller run count."""
    a, b = _as_matrix(x), _as_matrix(y)

    def draw(rng: np.random.Generator) -> np.ndarray:
        return _poi(stratified_resample(a, rng, n_boot), stratified_resample(b, rng, n_boot))

    return _bootstrap(lambda: probability_of_improvement(a, b), min(a.shape[0], b.shape[0]), draw,
                      seed)  # fmt: skip


# --- paired comparisons: variants of one seed share initial weights and env seeds --------------


def paired_ci(diffs: Values, n_boot: int = N_BOOT, seed: int = 0) -> Estimate:
    """Median of per-seed differences X - Y with a percentile bootstrap interval of the median
    (seeds resampled as pairs, so what the seeds share cancels out of the difference)."""
    return _of_runs(diffs, np.median, n_boot, seed)


def wilcoxon_p(diffs: Values) -> float:
    """Two-sided Wilcoxon signed-rank p of per-seed differences (exact for small n); 1 when every
    difference is 0 (nothing to rank), NaN with fewer than two pairs."""
    d = _finite(diffs)
    if len(d) < 2:
        return math.nan
    return float(scipy_stats.wilcoxon(d, zero_method="wilcox").pvalue) if np.any(d) else 1.0


@functools.cache  # fixed RNG: the same answer every call, and the report asks more than once
def false_positive_rate(rule: str, n: int, trials: int = 400, n_boot: int = 2_000) -> float:
    """How often a rule calls two groups of ``n`` seeds different when they are not: both drawn
    from one normal distribution. ``rule`` is ``"poi"`` (the interval of P(X > Y) excludes 1/2,
    unpaired) or ``"paired"`` (the interval of the median paired difference excludes 0)."""
    rng = np.random.default_rng(12345)
    hits = 0
    for t in range(trials):
        x, y = rng.normal(size=n), rng.normal(size=n)
        if rule == "poi":
            e, null = poi_ci(x, y, n_boot=n_boot, seed=t), 0.5
        else:
            e, null = paired_ci(x - y, n_boot=n_boot, seed=t), 0.0
        hits += e.low > null or e.high < null
    return hits / trials
