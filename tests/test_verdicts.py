"""The verdict rules a referee asked for (issue 19), each flipped on small synthetic runs: paired
better or worse, non-inferior or not, multipliers engaged or not, identical arms, the Fig. 2
readings, and Table 1's bold. Runs are built in memory, so these tests are quick."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats

from mpac.plan.sweeps import Variant
from mpac.report import claims as cd
from mpac.report import render, table
from mpac.report import reproduction as rep
from mpac.report.claims import Compared
from mpac.report.runs import Run, RunSet
from mpac.report.scores import (
    BETTER,
    IDENTICAL,
    NO_DIFFERENCE,
    WORSE,
    area,
    compare,
    paired,
)
from mpac.report.stats import false_positive_rate, iqm, paired_ci, wilcoxon_p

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
    if relation != NO_DIFFERENCE:
        assert c.paired.diff.mean == pytest.approx(offset) and c.paired.p < 0.01


def test_the_paired_test_decides_only_on_enough_shared_seeds():
    """Groups of 5 and 7 seeds that share 2: the paired test would call a shift of 15 better on
    2 pairs; with fewer than MIN_SEEDS pairs the unpaired comparison decides. On 5 pairs, paired."""
    shifted = {s: c + 15.0 for s, c in base_curves().items()}
    a2c = base_curves()
    x, y = runset("M-PAC", {s: shifted[s] for s in range(5)}), runset("A2C", a2c)
    y.runs = {s: r for s, r in y.runs.items() if s >= 3}
    assert paired(x, y, area("all")).relation == BETTER  # what 2 pairs alone would say
    few = rep.compared(x, y, area("all"))
    assert few.paired is None and few.relation == few.comparison.relation != BETTER
    enough = rep.compared(
        runset("M-PAC", {s: shifted[s] for s in range(5)}), runset("A2C", a2c), area("all")
    )
    assert enough.paired is not None and enough.paired.n == 5 and enough.relation == BETTER


def test_identical_arms_are_named_not_compared():
    same = runset("M-PAC (entropy)", base_curves())
    c = compared(same, runset("A2C", base_curves()))
    assert c.relation == IDENTICAL and c.paired.same == 10 and c.paired.identical
    part = cd.Expect("{x} learns faster", "f")
    found = rep.rule_expect(part, {"f": c}, None)
    assert not found.holds and found.untestable
    # nine of ten seeds alike is still identical (IDENTICAL_SHARE); five of ten is not
    for changed, identical in ((1, True), (5, False)):
        curves = base_curves()
        for s in range(changed):
            curves[s] = curves[s] + 1.0
        c = compared(runset("M-PAC", curves), runset("A2C", base_curves()))
        assert c.paired.identical is identical


def test_verdict_is_untestable_only_when_every_failure_is():
    ok = cd.PartResult("Expect", "a", True, {})
    idle = cd.PartResult("Expect", "b", False, {}, untestable=True)
    bad = cd.PartResult("Expect", "c", False, {})
    assert rep.verdict([ok, ok]) == cd.SUPPORTED
    assert rep.verdict([ok, idle]) == cd.UNTESTABLE
    assert rep.verdict([idle, bad]) == cd.NOT_SUPPORTED


def test_a_superiority_part_failed_on_no_difference_is_not_shown_not_contradicted():
    """No detectable difference is absence of evidence ("not shown"); worse is "does not hold".
    The verdict table counts the parts that hold; a paired difference whose Wilcoxon p is above
    0.05 is marked weak."""
    a2c = runset("A2C", base_curves())
    wobble = {
        s: c + np.where(np.arange(len(c)) > 0, (-1.0) ** s * 5, 0) for s, c in base_curves().items()
    }
    rule = cd.Expect("{x} learns faster than A2C", "f")
    parts = []
    for curves, state in ((wobble, "not shown"), (base_curves(-15.0), "does not hold")):
        found = rep.rule_expect(rule, {"f": compared(runset("M-PAC", curves), a2c)}, None)
        assert not found.holds and render.holds_text(found) == state
        parts.append(found)
    ok = cd.PartResult("Expect", "a", True, {})
    result = cd.ClaimResult(1, "s", (), cd.NOT_SUPPORTED, {}, [ok, *parts])
    assert render.parts_held(result) == "1 of 3"
    why = render.why(result, cd.Claim(1, "s", (), {}, (), ()))
    assert why.index("does not hold: ") < why.index("not shown: ")
    # four of five pairs one way: the bootstrap interval of the median excludes 0, while the
    # exact Wilcoxon p of 5 pairs cannot go below 0.0625
    x = runset("X", {s: base_curves(10.0)[s] for s in range(5)})
    y = runset("Y", {s: base_curves()[s] for s in range(5)})
    c = compared(x, y)
    assert c.relation == BETTER and c.paired.p > 0.05 and render.weak(c)
    assert "better (weak evidence: Wilcoxon p above 0.05)" in render.relation_text(c)
    assert render.comparison_row(c).endswith("| **better** (weak) |")
    assert not render.weak(compared(runset("M-PAC", base_curves(15.0)), a2c))


def test_paired_statistics_are_the_median_and_scipys_wilcoxon():
    d = np.array([3.0, -1.0, 4.0, 1.5, 5.0, 9.0, 2.0, -6.0, 5.5, 3.5])
    est = paired_ci(d)
    assert est.mean == np.median(d) and est.low <= est.mean <= est.high
    assert wilcoxon_p(d) == pytest.approx(scipy_stats.wilcoxon(d).pvalue)
    assert wilcoxon_p(np.zeros(5)) == 1.0  # nothing to rank
    assert not paired_ci(d[:1]).has_interval


@pytest.mark.parametrize(("offset", "non_inferior"), [(-10.0, True), (-80.0, False)])
def test_not_worse_is_non_inferiority_against_the_stated_margin(offset, non_inferior):
    """The margin is 5% of the observed range (step-0 IQM to the better IQM on the area): ~26."""
    a2c = runset("A2C", base_curves())
    curves = {s: c.copy() for s, c in base_curves().items()}
    for s in curves:
        curves[s][1:] += offset
    c = compared(runset("M-PAC", curves), a2c)
    assert c.relation == WORSE  # worse in the superiority sense in both cases
    step0 = [curve[0] for curve in (*base_curves().values(), *curves.values())]
    best = max(c.comparison.x_iqm.mean, c.comparison.y_iqm.mean)
    assert c.paired.margin == pytest.approx(0.05 * (best - iqm(step0)))
    found = rep.rule_not_worse(cd.NotWorse("t", "r"), {"r": [c]}, None)
    assert found.holds is non_inferior and c.paired.non_inferior is non_inferior


# -- constraints over all of training -----------------------------------------------------------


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
    over = rep.constraint_over_training(constrained_run(values, lam), "k", 0.10)
    # 0.105 is within 0.1 * 1.10: six of nine epochs; within from epoch 5 on
    assert (over["within"], over["epochs"], over["settled"]) == (6, 9, 5)
    assert over["engaged"] and over["active"] == 9
    idle = rep.constraint_over_training(constrained_run(values, np.zeros(10)), "k", 0.10)
    assert not idle["engaged"] and idle["active"] == 0
    late = values.copy()
    late[-1] = 0.3
    assert rep.constraint_over_training(constrained_run(late, lam), "k", 0.10)["settled"] is None


def _row(pref: str, engaged: int, settled_runs: int, within: float = 0.5, agree=(9, 10)):
    return {
        "group": "G",
        "preference": pref,
        "n": 10,
        "engaged": engaged,
        "settled_runs": settled_runs,
        "within_share": within,
        "agree": agree[0],
        "total": agree[1],
        "active_share": 0.5,
    }


@pytest.mark.parametrize(
    ("engaged", "settled", "holds"), [(10, 10, True), (0, 10, False), (10, 4, False)]
)
def test_claim_4_gate_needs_engaged_and_settled_constraints(engaged, settled, holds):
    facts = {"c": {"rows": [_row("reference", engaged, settled), _row("gail", 10, 10)]}}
    found = rep.rule_engaged(cd.Engaged("t", "c", ("reference", "gail")), facts, None)
    assert found.holds is holds


def test_lambda_rule_is_untestable_when_no_multiplier_engaged():
    rule = cd.LambdaFollows("t", "c")
    engaged = {"c": {"rows": [_row("conserve", 10, 10), _row("entropy", 0, 10, agree=(0, 0))]}}
    found = rep.rule_lambda_follows(rule, engaged, None)
    assert found.holds and not found.untestable and found.values["idle"] == ["G / entropy"]
    pooled = {
        "c": {
            "rows": [_row("conserve", 10, 10, agree=(99, 100)), _row("gail", 5, 5, agree=(6, 10))]
        }
    }
    found = rep.rule_lambda_follows(rule, pooled, None)
    assert found.holds  # 105 of 110 pooled, while one cell agrees in 6 of 10 only
    assert found.values["lowest"] == {"cell": "G / gail", "agree": 6, "total": 10}
    assert "the least: G / gail, 6 of 10 (60.0%)" in render.part_text(found)
    idle = {"c": {"rows": [_row("entropy", 0, 10, agree=(500, 500))]}}
    found = rep.rule_lambda_follows(rule, idle, None)
    assert not found.holds and found.untestable


@pytest.mark.parametrize(("within", "holds"), [(0.95, True), (0.44, False)])
def test_held_throughout_reads_every_epoch_share(within, holds):
    facts = {"c": {"rows": [_row("conserve", 10, 10, within), _row("entropy", 0, 10, 1.0)]}}
    assert rep.rule_held_throughout(cd.HeldThroughout("t", "c"), facts, None).holds is holds


def test_a_constraint_still_violated_at_the_end_is_named_so():
    rows = [_row("gail", 10, 2, within=0.66) | {"met": 2}, _row("reference", 10, 10, within=0.5)]
    found = rep.rule_held_throughout(cd.HeldThroughout("t", "c"), {"c": {"rows": rows}}, None)
    text = render.part_text(found)
    assert "G / gail 66% (met at the end in 2 of 10 runs)" in text
    assert "G / reference 50%," not in text and text.endswith("G / reference 50%)")


# -- Fig. 2's statements -------------------------------------------------------------------------


@pytest.mark.parametrize(("active", "holds"), [(0.95, True), (0.23, False)])
def test_used_throughout(active, holds):
    row = _row("conserve", 10, 10) | {"active_share": active}
    found = rep.rule_used_throughout(
        cd.UsedThroughout("t", "c", "conserve"), {"c": {"rows": [row]}}, None
    )
    assert found.holds is holds


@pytest.mark.parametrize(("late_reference", "holds"), [(0.05, True), (0.5, False)])
def test_bc_heavily_used_near_the_beginning_reads_its_own_later_weight(late_reference, holds):
    """lambda_reference above lambda_GAIL early is not enough: it must also be above its own
    value over the last 10% (a lambda that rises and stays up is not used "near the beginning")."""
    n = 20
    ref = np.concatenate([[0.0], np.full(2, 0.3), np.full(n - 2, late_reference)])
    gail = np.concatenate([[0.0], np.full(n, 0.1)])
    columns = {"lambda/reference": ref, "lambda/gail": gail}
    rs = runset("G", {s: np.zeros(n + 1) for s in SEEDS}, {"columns": columns})
    ctx = type("Ctx", (), {"of": lambda self, g: rs})()
    gaps = rep.measure_lambda_gaps(cd.LambdaGaps(cd.FIG2, "gail", "reference"), ctx)
    assert gaps["early"].high < 0  # reference above GAIL early, in both cases
    assert gaps["b_fall"].mean == pytest.approx(0.3 - late_reference)
    assert rep.rule_starts_above(cd.StartsAbove("t", "g"), {"g": gaps}, None).holds is holds


def test_lambda_controls_when_its_term_weighs_against_the_entropy_term():
    n = 10
    entropy = np.full(n + 1, 2.0)  # H = 2: an entropy term of 0.2
    lam = np.linspace(0, 0.05, n + 1)
    d = np.full(n + 1, 0.01)  # lambda * d at most 5e-4: 0.25% of the entropy term
    columns = {"loss/entropy": entropy, "lambda/conserve": lam, "violation/conserve": d}
    weak = runset("W", {s: np.zeros(n + 1) for s in SEEDS}, {"columns": columns})
    strong = runset(
        "S",
        {s: np.zeros(n + 1) for s in SEEDS},
        {"columns": columns | {"lambda/conserve": lam * 1000}},
    )
    part = cd.Controls("t", "w", "conserve", "c")
    settled = {"rows": [_row("conserve", 10, 10)]}
    for rs, holds in ((weak, False), (strong, True)):
        ctx = type("Ctx", (), {"of": lambda self, g, rs=rs: rs})()
        w = rep.measure_lambda_weight(cd.LambdaWeight(cd.FIG2, ("conserve",)), ctx)
        assert rep.rule_controls(part, {"w": w, "c": settled}, None).holds is holds
    assert w["prefs"]["conserve"]["ratio"] == pytest.approx(0.05 * 1000 * 0.01 / 0.2)
    # a weight that is large only because the constraint stays violated does not control it:
    # the constraint must then settle in most runs
    for engaged, settled_runs, holds in ((10, 10, True), (10, 5, False), (4, 10, False)):
        rows = {"rows": [_row("conserve", engaged, settled_runs)]}
        assert rep.rule_controls(part, {"w": w, "c": rows}, None).holds is holds


# -- Table 1 -------------------------------------------------------------------------------------


def test_table1_bolds_only_a_detectable_difference():
    a2c = runset("A2C", base_curves())
    near = {
        s: c + np.where(np.arange(len(c)) > 0, (-1.0) ** s * 3, 0) for s, c in base_curves().items()
    }
    far = {s: c + np.where(np.arange(len(c)) > 0, 40.0, 0) for s, c in base_curves().items()}
    assert table.ours_relation(runset("M-PAC", near), a2c) == NO_DIFFERENCE
    assert table.ours_relation(runset("M-PAC", far), a2c) == BETTER
    row = pd.Series(
        {
            "ours_a2c_mean": 1.0,
            "ours_a2c_ci_low": 0.5,
            "ours_a2c_ci_high": 1.5,
            "ours_a2c_n": 10,
            "ours_mpac_mean": 2.0,
            "ours_mpac_ci_low": 1.5,
            "ours_mpac_ci_high": 2.5,
            "ours_mpac_n": 10,
            "mpac_paper_a2c": 1.0,
            "mpac_paper_ppo": 2.0,
            "mpac_paper_mpac": 3.0,
            "ppo_paper_a2c": 1.0,
            "mpac_paper_a2c_text": "1",
            "mpac_paper_ppo_text": "2",
            "mpac_paper_mpac_text": "3",
            "ppo_paper_a2c_text": "1",
        }
    )
    for relation, bold in ((NO_DIFFERENCE, []), (BETTER, [1]), (WORSE, [0])):
        cells = table._cells(pd.concat([row, pd.Series({"ours_relation": relation})]), latex=False)
        assert [i for i in (0, 1) if cells[i].startswith("**")] == bold


def test_false_positive_rates_are_printed_from_a_fixed_simulation():
    rate = false_positive_rate("poi", 5, trials=200, n_boot=500)
    assert rate == false_positive_rate("poi", 5, trials=200, n_boot=500)
    assert 0.0 < rate < 0.25
