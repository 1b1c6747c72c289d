"""Per-run scores the claims compare (the area under the evaluation curve, or a third or the last
tenth of it; the final evaluation), and two groups compared (:func:`compared`): by rliable's
P(X > Y), and, where they share seeds, paired (the median per-seed difference and a Wilcoxon p),
then the primary test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mpac.report.runs import Run, RunSet
from mpac.report.stats import Estimate, iqm_ci, paired_ci, poi_ci, wilcoxon_p

Score = Callable[[Run], float]
BETTER, WORSE, NO_DIFFERENCE = "better", "worse", "no detectable difference"
TOO_FEW = "too few runs to tell"
IDENTICAL = "identical"  # equal evaluation curves seed for seed: not compared
MIN_SEEDS = 5  # a claim waits until every group it reads has this many finished seeds
# arms whose evaluation curves are equal in at least this share of their shared seeds are named
# identical (a multiplier that never leaves 0 makes M-PAC's loss A2C's; a seed or two may still
# differ by run-to-run numerics)
IDENTICAL_SHARE = 0.8
MARGIN_SHARE = 0.05  # non-inferiority margin: 5% of the observed step-0-to-best range


def relation(e: Estimate, null: float) -> str:
    """Better (worse) where the interval lies above (below) ``null``."""
    if not e.has_interval:
        return TOO_FEW
    return BETTER if e.low > null else WORSE if e.high < null else NO_DIFFERENCE


def final_score(run: Run) -> float:
    return run.final_score


def initial_score(run: Run) -> float:
    """The evaluation before any training (step 0)."""
    m = run.metrics
    return float(m.loc[m["env_steps"] == 0, "eval_return_mean"].iloc[0])


def area(part: str = "all") -> Score:
    """Mean evaluation return over ``all`` evaluations, the ``early`` or ``late`` third, or the
    ``last10`` percent (a final score less noisy than the last evaluation alone)."""

    def score(run: Run) -> float:
        x = run.metrics.loc[run.metrics["env_steps"] > 0, "eval_return_mean"].to_numpy(np.float64)
        third, tenth = max(1, len(x) // 3), max(1, round(len(x) / 10))
        window = {"all": x, "early": x[:third], "late": x[-third:], "last10": x[-tenth:]}[part]
        return float(window.mean()) if len(window) else float("nan")

    score.__name__ = f"area_{part}"
    return score


def column_window(column: str, fraction: float = 0.1, last: bool = True) -> Score:
    """Mean of a metrics column over the last (or first) ``fraction`` of the evaluations."""

    def score(run: Run) -> float:
        x = run.metrics.loc[run.metrics["env_steps"] > 0, column].to_numpy(dtype=np.float64)
        k = max(1, round(len(x) * fraction))
        window = x[-k:] if last else x[:k]
        return float(np.nanmean(window)) if len(window) else float("nan")

    return score


def scores(runset: RunSet, score: Score) -> np.ndarray:
    return np.array([score(runset.runs[s]) for s in sorted(runset.runs)], dtype=np.float64)


@dataclass(frozen=True)
class Comparison:
    """Group X against group Y on one score: IQMs with intervals and P(X > Y)."""

    x: str
    y: str
    score: str
    x_iqm: Estimate
    y_iqm: Estimate
    poi: Estimate

    @property
    def relation(self) -> str:
        """X better, worse, or no detectable difference (the PoI interval holds 1/2)."""
        return relation(self.poi, 0.5)


def compare(x: RunSet, y: RunSet, score: Score, x_name: str = "", y_name: str = "") -> Comparison:
    sx, sy = scores(x, score), scores(y, score)
    return Comparison(x_name or x.variant.label, y_name or y.variant.label, score.__name__,
                      iqm_ci(sx), iqm_ci(sy), poi_ci(sx, sy))  # fmt: skip


@dataclass(frozen=True)
class Paired:
    """X - Y per shared seed: the median difference [95% bootstrap CI], the Wilcoxon p, how many
    seeds have identical evaluation curves, and the non-inferiority margin on this score."""

    diff: Estimate  # its ``mean`` field holds the median difference (stats.paired_ci)
    p: float
    same: int  # shared seeds whose evaluation curves are equal
    margin: float  # MARGIN_SHARE of the observed range (step-0 IQM to the better group's IQM)

    @property
    def n(self) -> int:
        return self.diff.n

    @property
    def identical(self) -> bool:
        return self.n > 0 and self.same >= IDENTICAL_SHARE * self.n

    @property
    def relation(self) -> str:
        """Superiority: the interval of the median difference above (below) 0; identical arms
        are not compared."""
        return IDENTICAL if self.identical else relation(self.diff, 0.0)

    @property
    def non_inferior(self) -> bool:
        """X is not worse than Y by more than the margin: the interval's low end above -margin."""
        return self.diff.has_interval and self.diff.low > -self.margin


def _curve(run: Run) -> np.ndarray:
    return run.metrics["eval_return_mean"].to_numpy(dtype=np.float64)


def paired(x: RunSet, y: RunSet, score: Score, comparison: Comparison | None = None) -> Paired:
    """X against Y on the seeds both have. The margin is MARGIN_SHARE of the distance from the
    step-0 IQM of both groups' runs to the better group's IQM on ``score`` (the observed range of
    learning), so it is stated in the score's own units."""
    shared = sorted(set(x.runs) & set(y.runs))
    diffs = np.array([score(x.runs[s]) - score(y.runs[s]) for s in shared], dtype=np.float64)
    same = sum(np.array_equal(_curve(x.runs[s]), _curve(y.runs[s])) for s in shared)
    margin = float("nan")
    if comparison is not None and shared:
        start = iqm_ci(np.concatenate([scores(x, initial_score), scores(y, initial_score)])).mean
        best = max(comparison.x_iqm.mean, comparison.y_iqm.mean)
        margin = MARGIN_SHARE * abs(best - start)
    return Paired(paired_ci(diffs), wilcoxon_p(diffs), int(same), margin)


@dataclass
class Compared:
    """A comparison with the seeds of each side, and its paired test where the groups share
    seeds (then the primary one)."""

    comparison: Comparison
    n: tuple[int, int]
    paired: Paired | None = None

    @property
    def relation(self) -> str:
        return self.paired.relation if self.paired is not None else self.comparison.relation


def compared(x: RunSet, y: RunSet, score: Score, x_name: str = "", y_name: str = "") -> Compared:
    """X against Y, paired where they share MIN_SEEDS seeds (2 pairs call "better" a quarter of
    the time under the null), else by P(X > Y) alone."""
    c = compare(x, y, score, x_name, y_name)
    shared = len(set(x.runs) & set(y.runs)) >= MIN_SEEDS
    return Compared(c, (x.n, y.n), paired(x, y, score, c) if shared else None)


def learned(runset: RunSet, name: str = "") -> Compared:
    """Did the group learn at all: its final evaluations against the same runs' step-0 ones,
    paired by run."""
    final, start = scores(runset, final_score), scores(runset, initial_score)
    name = name or runset.variant.label
    c = Comparison(f"{name}, final", f"{name}, before training", "final_score", iqm_ci(final),
                   iqm_ci(start), poi_ci(final, start))  # fmt: skip
    d = final - start
    pr = Paired(paired_ci(d), wilcoxon_p(d), 0, float("nan")) if runset.n else None
    return Compared(c, (runset.n, runset.n), pr)
