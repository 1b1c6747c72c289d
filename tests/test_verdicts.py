"""The verdict rules, each flipped on small synthetic runs built in memory: paired better or
worse, a null that rules a gain out or not, identical arms, a preference that never acted,
constraints judged after they settle and at the end, the scale's combination and confidence."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats

from mpac.plan.sweeps import Variant
from mpac.report import claims as cl
from mpac.report import verdicts as v
from mpac.report.claims import (
    CONTRADICTED,
    INCONCLUSIVE,
    NOT_TESTED,
    PARTLY,
    REPRODUCED,
    Constraints,
    Group,
)  # fmt: skip
from mpac.report.runs import Run, RunSet
from mpac.report.scores import (
    BETTER,
    IDENTICAL,
    NO_DIFFERENCE,
    WORSE,
    Compared,
    area,
    compare,
    paired,
)  # fmt: skip
from mpac.report.stats import Estimate, false_positive_rate, iqm, paired_ci, wilcoxon_p

SEEDS = range(10)
EPOCHS = 20


def runset(label: str, curves: dict[int, np.ndarray], extra=None) -> RunSet:
    """One run per seed with the given evaluation curve (step 0 first) and extra columns."""
    variant = Variant(label.lower(), label, "mpac", tuple((extra or {}).get("prefs", ())))
    rs = RunSet("pendulum", variant, tuple(curves))
    for seed, curve in curves.items():
        frame = {"env_steps": np.arange(len(curve)) * 1000, "epoch": np.arange(len(curve))}
        frame["eval_return_mean"] = curve
        frame.update((extra or {}).get("columns", {}))
        summary = {"final_score": float(curve[-1])}
        rs.runs[seed] = Run(seed, Path(f"/{label}/{seed}"), pd.DataFrame(frame), summary)
    return rs


def base_curves(offset: float = 0.0, noise: float = 20.0) -> dict[int, np.ndarray]:
    """A learning curve from -1200 to -200; each seed has its own noise (shared across arms)."""
    out = {}
    for s in SEEDS:
        rng = np.random.default_rng(s)
        curve = np.linspace(-1200, -200, EPOCHS + 1) + rng.normal(0, noise, EPOCHS + 1) + 50 * s
        curve[1:] += offset  # step 0 is the same policy for every arm of a seed
        out[s] = curve
    return out


def compared(x: RunSet, y: RunSet) -> Compared:
    score = area("all")
    c = compare(x, y, score)
    return Compared(c, (x.n, y.n), paired(x, y, score, c))


# -- paired comparisons --------------------------------------------------------------------------



@pytest.mark.parametrize(
    ("offset", "relation"), [(15.0, BETTER), (-15.0, WORSE), (0.001, NO_DIFFERENCE)]
)
def test_paired_test_sees_a_shift_that_seed_spread_hides(offset, relation):
    """A shift of 15 against a seed spread of 450: paired, detected; unpaired, not."""
    a2c = runset("A2C", base_curves())
    shifted = {s: c.copy() for s, c in base_curves().items()}
    for s in shifted:
        shifted[s][1:] += offset + (0.0 if relation != NO_DIFFERENCE else (-1) ** s * 5)
    c = compared(runset("M-PAC", shifted), a2c)
    assert c.relation == relation
    assert c.comparison.relation == NO_DIFFERENCE  # rliable's unpaired P(X > Y)


def test_paired_statistics_are_the_median_and_scipys_wilcoxon():
    d = np.array([3.0, -1.0, 4.0, 1.5, 5.0, 9.0, 2.0, -6.0, 5.5, 3.5])
    est = paired_ci(d)
    assert est.mean == np.median(d) and est.low <= est.mean <= est.high
    assert wilcoxon_p(d) == pytest.approx(scipy_stats.wilcoxon(d).pvalue)
    assert wilcoxon_p(np.zeros(5)) == 1.0  # nothing to rank


def weight(ratio: float) -> dict:
    return {"prefs": {"conserve": {"ratio": ratio, "epoch": 3, "term": 0.0, "entropy": 0.1}}}


@pytest.mark.parametrize(
    ("offset", "wobble", "acted", "state"),
    [
        (15.0, 0, 1.0, REPRODUCED),  # better
        (-15.0, 0, 1.0, CONTRADICTED),  # worse
        (0.0, 5, 1.0, CONTRADICTED),  # a null whose interval rules out a gain of the margin
        (0.0, 60, 1.0, INCONCLUSIVE),  # a null too wide to rule one out
        (15.0, 0, 1e-5, INCONCLUSIVE),  # the preference never acted
    ],
)
def test_a_speed_up_is_reproduced_contradicted_or_inconclusive(offset, wobble, acted, state):
    curves = {s: c + np.where(np.arange(len(c)) > 0, offset + (-1.0) ** s * wobble, 0)
              for s, c in base_curves().items()}  # fmt: skip
    row = cl.compared_row(compared(runset("M-PAC", curves), runset("A2C", base_curves())),
                         weight(acted))  # fmt: skip
    assert row["state"] == state, row


def test_identical_arms_are_inconclusive_and_named():
    c = compared(runset("M-PAC (entropy)", base_curves()), runset("A2C", base_curves()))
    assert c.relation == IDENTICAL
    row = cl.compared_row(c)
    assert row["state"] == INCONCLUSIVE and "identical" in row["reason"]


def test_weak_evidence_is_flagged_and_lowers_the_confidence():
    """Four of five pairs one way: the interval of the median excludes 0, the exact Wilcoxon p
    of 5 pairs cannot go below 0.0625."""
    x = runset("X", {s: base_curves(10.0)[s] for s in range(5)})
    y = runset("Y", {s: base_curves()[s] for s in range(5)})
    row = cl.compared_row(compared(x, y))
    assert row["state"] == REPRODUCED and row["weak"]
    assert v.confidence(1.0, 10, 0) == "high" and v.confidence(1.0, 10, 1) == "medium"
    assert v.confidence(1.0, 5, 0) == "medium" and v.confidence(0.004, 10, 0) == "low"


@pytest.mark.parametrize(
    ("states", "combined"),
    [
        ([REPRODUCED, REPRODUCED], REPRODUCED),
        ([REPRODUCED, CONTRADICTED], PARTLY),
        ([INCONCLUSIVE, CONTRADICTED], CONTRADICTED),
        ([INCONCLUSIVE, INCONCLUSIVE], INCONCLUSIVE),
        ([PARTLY, INCONCLUSIVE], PARTLY),
        ([NOT_TESTED], NOT_TESTED),
    ],
)
def test_states_combine_into_the_verdict_scale(states, combined):
    assert v.combine(states) == combined


def constrained_run(values: np.ndarray, lam: np.ndarray, threshold: float = 0.1) -> Run:
    n = len(values)
    frame = pd.DataFrame(
        {
            "env_steps": np.arange(n) * 1000,
            "epoch": np.arange(n),
            "eval_return_mean": np.zeros(n),
            "lambda/k": lam,
            "violation/k": np.concatenate([[np.nan], values[1:]]),
            "threshold/k": threshold,
        }
    )
    return Run(0, Path("/k"), frame, {"final_score": 0.0})


def test_share_within_first_settled_epoch_and_engagement():
    values = np.array([0, 0.3, 0.3, 0.05, 0.3, 0.05, 0.05, 0.05, 0.105, 0.05])
    lam = np.array([0, 0.1, 0.2, 0.19, 0.25, 0.24, 0.23, 0.22, 0.221, 0.21])
    over = cl.constraint_over_training(constrained_run(values, lam), "k", 0.10)
    # 0.105 is within 0.1 * 1.10: six of nine epochs; within from epoch 5 on
    assert (over["within"], over["epochs"], over["settled"]) == (6, 9, 5)
    assert over["engaged"] and over["active"] == 9
    idle = cl.constraint_over_training(constrained_run(values, np.zeros(10)), "k", 0.10)
    assert not idle["engaged"] and idle["active"] == 0
    late = values.copy()
    late[-1] = 0.3
    assert cl.constraint_over_training(constrained_run(late, lam), "k", 0.10)["settled"] is None


def constraint_rows(values: np.ndarray, lam: np.ndarray) -> dict:
    group = RunSet("pendulum", Variant("m", "M", "mpac", ("k",)), tuple(range(5)))
    group.runs = {s: constrained_run(values, lam) for s in range(5)}
    ctx = cl.Context(None, Path("."), {"a": {("pendulum", "m"): group}})
    return Constraints((Group("a", "m"),)).measure(ctx)["rows"][0]


@pytest.mark.parametrize(
    ("tail", "state"),
    [(0.05, REPRODUCED), (0.3, CONTRADICTED)],
)
def test_a_constraint_is_judged_after_it_settles_and_at_the_end(tail, state):
    """Violated for the first 40% of training: a transient when it then settles (reproduced,
    with the share of all epochs within beside it); violated at the end, contradicted."""
    values = np.array([0, 0.3, 0.3, 0.3, 0.3] + [tail] * 6)
    lam = np.cumsum(np.where(values > 0.1, 0.01, -0.001)).clip(0)
    r = cl.constraint_row(constraint_rows(values, lam), 0.1)
    assert r["state"] == state
    assert r["within_share"] == pytest.approx(0.6 if state == REPRODUCED else 0.0)


def test_false_positive_rates_are_printed_from_a_fixed_simulation():
    assert false_positive_rate("paired", 5) == false_positive_rate("paired", 5)
    assert 0 < false_positive_rate("paired", 10) < 0.2
    assert not math.isnan(iqm([1.0, 2.0, 3.0])) and Estimate(1, 0, 2, 3).has_interval
    assert compare and area and paired and Compared and pd  # the helpers above use them
