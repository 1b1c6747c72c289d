"""The reproduction report: rliable's metrics, and verdicts that follow from synthetic runs.

The runs are written for every cell of the real sweeps at their ``reproduce_at`` scale, with
curves chosen so that each claim's answer is known: on Pendulum every M-PAC variant learns faster
than A2C (seed for seed: one seed's noise is shared by its variants, as its env seeds are),
removing reference slows early learning and removing GAIL late learning, the GAIL multiplier
overtakes BC's, multipliers follow projected gradient ascent, constraints are violated only in the
first 5% of training, and conserve's multiplier stays above 0 throughout; on ALE nothing learns.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from rliable import metrics
from scipy import stats as scipy_stats

from mpac.plan.sweeps import load_sweeps
from mpac.report import claims as claims_data
from mpac.report import moved, precision, render
from mpac.report import reproduction as rep
from mpac.report.claims import (
    NOT_SUPPORTED,
    NOT_TESTABLE,
    PENDING,
    SUPPORTED,
    ClaimResult,
    Compared,
    PartResult,
)
from mpac.report.scores import (
    BETTER,
    IDENTICAL,
    NO_DIFFERENCE,
    WORSE,
    Comparison,
    area,
    compare,
    learned,
)
from mpac.report.stats import (
    Estimate,
    _poi,
    false_positive_rate,
    iqm,
    iqm_ci,
    poi_ci,
    probability_of_improvement,
    wilcoxon_p,
)

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps"
PUBLISHED = ROOT / "paper" / "published_table1.csv"
BEFORE = ROOT / "paper" / "claims_before_rerun.json"  # the verdicts before the rerun (issue 15)
BENCH = ROOT / "results" / "bench"  # the precision evidence (issue 14)
THRESHOLD = {"entropy": 2.0, "conserve": 0.03, "reference": 1.0, "gail": 0.5}

# -- rliable's metrics and the stratified bootstrap ----------------------------------------------


def test_iqm_is_rliables_and_the_25_percent_trimmed_mean():
    x = np.random.default_rng(0).normal(size=(10, 3))
    assert iqm(x) == pytest.approx(float(metrics.aggregate_iqm(x)))
    assert iqm(x) == pytest.approx(scipy_stats.trim_mean(x.ravel(), 0.25))


def test_vectorised_probability_of_improvement_equals_rliables():
    rng = np.random.default_rng(1)
    x, y = rng.normal(0.3, 1, size=(10, 4)), rng.normal(0, 1, size=(7, 4))
    y[0, 0] = x[0, 0]  # a tie counts one half
    assert float(_poi(x, y)) == pytest.approx(float(metrics.probability_of_improvement(x, y)))
    assert probability_of_improvement(x, y) + probability_of_improvement(y, x) == pytest.approx(1)


def test_intervals_hold_the_point_and_separate_only_separated_groups():
    rng = np.random.default_rng(2)
    low, high, same = rng.normal(0, 1, 10), rng.normal(5, 1, 10), rng.normal(0, 1, 10)
    sep = poi_ci(high, low)
    assert sep.mean == 1.0 and sep.low > 0.5
    assert poi_ci(low, high).high < 0.5
    overlap = poi_ci(same, low)
    assert overlap.low < 0.5 < overlap.high
    est = iqm_ci(low)
    assert est.low <= est.mean <= est.high and est.n == 10
    assert poi_ci(low, high) == poi_ci(low, high)  # fixed resampling seed: reproducible
    assert not poi_ci(low[:1], high).has_interval


# -- synthetic runs -----------------------------------------------------------------------------


def _curve(epochs: int, final: float, start: float, speed: float) -> np.ndarray:
    """From ``start`` to ``final``; a larger ``speed`` gets there sooner."""
    t = np.arange(epochs + 1) / epochs
    return start + (final - start) * (1 - np.exp(-speed * t)) / (1 - np.exp(-speed))


def pendulum_curve(variant: str, seed: int, epochs: int, rng: np.random.Generator) -> np.ndarray:
    noise = rng.normal(0, 5, epochs + 1)
    if variant == "a2c":
        curve = _curve(epochs, -250, -1200, 1.0)
    elif variant == "mpac-all-no-reference":  # slower early, catches up late
        curve = _curve(epochs, -150, -1200, 3.0)
    elif variant == "mpac-all-no-gail":  # fast early, worse late
        curve = _curve(epochs, -300, -1200, 12.0)
    else:
        curve = _curve(epochs, -150, -1200, 8.0)
    return curve + noise + seed


def lambdas(values: np.ndarray, threshold: float, lr: float = 0.5) -> np.ndarray:
    """Projected gradient ascent on the epoch means: the rule M-PAC's multipliers follow."""
    lam, out = 0.0, [0.0]
    for v in values[1:]:
        lam = max(0.0, lam + lr * (v - threshold))
        out.append(lam)
    return np.array(out)


def constraint_values(pref: str, epochs: int) -> np.ndarray:
    """Violated in the first 5% of training, satisfied after: lambda rises, then falls."""
    c = THRESHOLD[pref]
    t = np.arange(epochs + 1)
    if pref == "entropy":
        return np.full(epochs + 1, 0.5 * c)  # never violated: lambda stays 0
    if pref == "gail":  # above its threshold later, within the tolerance: lambda climbs late
        return np.where((t >= 2 * epochs // 5) & (t < 17 * epochs // 20), 1.05 * c, 0.9 * c)
    if pref == "conserve":  # settles just below: lambda falls slowly, above 0 throughout
        return np.where(t < epochs // 20, 1.5 * c, 0.99 * c)
    return np.where(t < epochs // 20, 1.5 * c, 0.8 * c)


def write_run(results: Path, scale: str, env: str, variant, seed: int, budget: dict) -> None:
    run = results / scale / "runs" / env / variant.id / f"seed{seed}"
    run.mkdir(parents=True, exist_ok=True)
    epochs = budget["epochs"]
    num_envs = 8 if env == "pendulum" else 16
    rng = np.random.default_rng(seed)
    if env == "pendulum":
        returns = pendulum_curve(variant.id, seed, epochs, rng)
    else:  # no learning at this budget: noise around the untrained score
        returns = 100.0 + rng.normal(0, 10, epochs + 1)
    frame = {
        "env_steps": np.arange(epochs + 1) * budget["steps_per_epoch"] * num_envs,
        "epoch": np.arange(epochs + 1),
        "eval_return_mean": returns,
        "loss/entropy": 0.01,  # the policy's entropy H: an entropy term of 0.001
    }
    for pref in variant.preferences:
        values = constraint_values(pref, epochs)
        frame[f"lambda/{pref}"] = lambdas(values, THRESHOLD[pref])
        frame[f"violation/{pref}"] = np.concatenate([[np.nan], values[1:]])
        frame[f"threshold/{pref}"] = THRESHOLD[pref]
    pd.DataFrame(frame).to_csv(run / "metrics.csv", index=False)
    summary = {
        "env": env,
        "algo": variant.algo,
        "seed": seed,
        "scale": scale,
        "budget": budget,
        "final_score": float(returns[-1]),
        "code_version": "synthetic",
    }
    (run / "summary.json").write_text(json.dumps(summary))
    ale = env not in ("pendulum", "acrobot")
    precision = "bf16" if ale and variant.algo != "sb3_a2c" else "fp32"
    config = {"env": {"name": env, "num_envs": num_envs}, "precision": precision}
    (run / "config.yaml").write_text(yaml.safe_dump(config))


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    results = tmp_path_factory.mktemp("reproduction") / "results"
    plan = load_sweeps(SWEEPS)
    for sweep in plan.sweeps.values():
        scale = sweep.reproduce_at
        for cell in sweep.cells(scale):
            write_run(results, scale, cell.env, cell.variant, cell.seed, sweep.budgets[scale])
    return results


def claims(results: Path) -> dict[int, ClaimResult]:
    return {c.number: c for c in rep.compute_all(rep.load_context(results, SWEEPS, PUBLISHED))}


def part(claim: ClaimResult, text: str) -> PartResult:
    (found,) = [p for p in claim.parts if p.text == text]
    return found


def test_verdicts_follow_the_runs(cache):
    found = claims(cache)
    for number in (1, 2, 3, 6):
        assert found[number].verdict == SUPPORTED, (number, found[number].parts)
        assert all(p.holds for p in found[number].parts)
    assert found[4].verdict == NOT_TESTABLE and found[4].gate == 0  # nothing learned
    assert found[5].verdict == NOT_TESTABLE and found[5].gate == 0  # not at the paper's budget
    assert sum(c.relation == BETTER for c in found[5].facts["a2c_learned"]) == 0
    assert found[5].facts["published"]["higher"] == 3  # the paper's own Table 1
    assert found[5].facts["published"]["lower"] == 4


def test_parts_carry_the_numbers_behind_them(cache):
    found = claims(cache)
    held, moved, reward = found[1].parts
    # per group and preference, the share of all epochs within threshold: 96 of 100 per run
    shares = {(r["group"], r["preference"]): r["within_share"] for r in held.values["rows"]}
    assert shares[("M-PAC (conserve)", "conserve")] == pytest.approx(0.96)
    assert shares[("M-PAC (all four)", "gail")] == 1.0  # above threshold, within the tolerance
    assert moved.values["share"] >= claims_data.MIN_SHARE
    assert "M-PAC (all four) / entropy" in moved.values["idle"]  # never engaged: not counted
    assert {c.comparison.x for c in reward.values["comparisons"]} >= {"M-PAC (conserve)"}
    assert all(c.paired.non_inferior for c in reward.values["comparisons"])
    gaps = found[2].facts["gaps"]
    assert gaps["late"].low > 0 and gaps["early"].mean <= gaps["late"].mean
    assert found[3].facts["largest"]["value"] == 0.0


def test_a_claim_that_the_runs_contradict_is_not_supported(cache, tmp_path):
    """Make M-PAC (entropy) on Pendulum learn exactly like A2C: claim 3 no longer holds."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    a2c = results / "paper" / "runs" / "pendulum" / "a2c"
    entropy = results / "paper" / "runs" / "pendulum" / "mpac-entropy"
    for seed_dir in entropy.iterdir():
        m = pd.read_csv(seed_dir / "metrics.csv")
        m["eval_return_mean"] = pd.read_csv(a2c / seed_dir.name / "metrics.csv")["eval_return_mean"]
        m.to_csv(seed_dir / "metrics.csv", index=False)
    claim = claims(results)[3]
    # identical arms are named identical, not compared: the part is untestable, the claim too
    assert claim.verdict == claims_data.UNTESTABLE
    failed = part(claim, "M-PAC (entropy) learns faster than A2C (superiority, paired)")
    assert not failed.holds and failed.untestable
    assert failed.values["comparison"].relation == IDENTICAL
    assert failed.values["comparison"].paired.same == 10
    assert part(claim, "M-PAC (conserve) learns faster than A2C (superiority, paired)").holds


def test_claim_3_says_whether_its_two_conserve_arms_are_one_result(cache, tmp_path):
    """M-PAC (entropy + conserve) and M-PAC (conserve) differ only by the entropy preference:
    the report names them identical while their curves match seed for seed (the synthetic
    cache draws both from one curve per seed), and compares them once they differ."""
    import shutil

    twins = claims(cache)[3].facts["twins"]
    assert twins.relation == IDENTICAL and twins.paired.same == twins.paired.n == 10
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    noise = np.random.default_rng(0)
    _rewrite(
        results,
        "mpac-conserve",
        lambda m: m.__setitem__(
            "eval_return_mean", m["eval_return_mean"] + noise.normal(0, 1, len(m))
        ),
    )
    twins = claims(results)[3].facts["twins"]
    assert twins.paired.same == 0 and twins.relation != IDENTICAL


def test_constraints_that_cost_reward_do_not_support_claim_1(cache, tmp_path):
    """M-PAC (conserve) meets its constraint but ends far below A2C: claim 1 no longer holds."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed_dir in (results / "paper" / "runs" / "pendulum" / "mpac-conserve").iterdir():
        m = pd.read_csv(seed_dir / "metrics.csv")
        m["eval_return_mean"] = -1500.0 + m["epoch"]  # no learning
        m.to_csv(seed_dir / "metrics.csv", index=False)
    claim = claims(results)[1]
    assert claim.verdict == NOT_SUPPORTED
    held, moved, reward = claim.parts
    assert held.holds and moved.holds and not reward.holds
    assert reward.values["failing"] == ["M-PAC (conserve)"]
    worse = [c.comparison.x for c in reward.values["comparisons"] if c.relation == WORSE]
    assert worse == ["M-PAC (conserve)"]


def _rewrite(results: Path, variant: str, change) -> None:
    for seed_dir in (results / "paper" / "runs" / "pendulum" / variant).iterdir():
        m = pd.read_csv(seed_dir / "metrics.csv")
        change(m)
        m.to_csv(seed_dir / "metrics.csv", index=False)


def test_a_constraint_violated_for_a_fifth_of_training_fails_claim_1(cache, tmp_path):
    """Held at the end is not enough: conserve above its threshold + 10% in epochs 1-20."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def violate(m: pd.DataFrame) -> None:
        m.loc[m["epoch"].between(1, 20), "violation/conserve"] = 2 * THRESHOLD["conserve"]

    _rewrite(results, "mpac-conserve", violate)
    claim = claims(results)[1]
    held = claim.parts[0]
    assert not held.holds and claim.verdict == NOT_SUPPORTED
    (short,) = held.values["short"]
    assert (short["group"], short["preference"]) == ("M-PAC (conserve)", "conserve")
    assert short["within_share"] == pytest.approx(0.80)
    assert short["settled"] == 21 and short["final_value"].mean < THRESHOLD["conserve"]


def test_a_group_whose_runs_repeat_another_is_counted_once(cache, tmp_path):
    """The synthetic variants share their multipliers seed for seed, so each (group, preference)
    row after the first is named as the first's runs and left out of the pooled lambda share;
    once M-PAC (conserve)'s own multiplier differs in one epoch, it is counted."""
    import shutil

    shared = claims(cache)[1]
    rows = shared.facts["constraints"]["rows"]
    first = {}
    for r in rows:
        first.setdefault(r["preference"], r["group"])
        assert r["same_as"] == (
            None if first[r["preference"]] == r["group"] else first[r["preference"]]
        )
    counted = [r for r in rows if r["engaged"] and r["same_as"] is None]
    assert shared.parts[1].values["total"] == sum(r["total"] for r in counted)
    assert shared.facts["constraints"]["pairs"] == sum(r["n"] for r in rows if r["same_as"] is None)

    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def nudge(m: pd.DataFrame) -> None:
        m.loc[m["epoch"] == 50, "lambda/conserve"] += 1e-6

    _rewrite(results, "mpac-conserve", nudge)
    own = claims(results)[1]
    row = next(
        r
        for r in own.facts["constraints"]["rows"]
        if (r["group"], r["preference"]) == ("M-PAC (conserve)", "conserve")
    )
    assert row["same_as"] is None and row["engaged"] and row["total"] > 0
    assert own.parts[1].values["total"] == shared.parts[1].values["total"] + row["total"]


def test_an_entropy_lambda_that_moves_fails_claim_3(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def nudge(m: pd.DataFrame) -> None:
        m.loc[m["epoch"] == 3, "lambda/entropy"] = 1e-4

    _rewrite(results, "mpac-entropy", nudge)
    claim = claims(results)[3]
    stays = part(claim, "the entropy lambda stays 0 in every run")
    assert not stays.holds and stays.values["largest"] == pytest.approx(1e-4)
    # every run of M-PAC (entropy) was nudged, none of the other two groups read
    assert (stays.values["left_zero"], stays.values["runs"]) == (10, 30)
    assert "it left 0 in 10 of 30 runs" in render.part_text(stays)
    assert claim.verdict == NOT_SUPPORTED


def test_lambda_gail_below_reference_fails_claim_2(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def swap(m: pd.DataFrame) -> None:
        m["lambda/gail"], m["lambda/reference"] = m["lambda/reference"], m["lambda/gail"]

    _rewrite(results, "mpac-all", swap)
    claim = claims(results)[2]
    ends = claim.parts[-1]
    assert ends.kind == "EndsAbove" and not ends.holds
    assert ends.values["gaps"]["late"].high < 0
    assert claim.verdict == NOT_SUPPORTED


def _comparison(relation: str) -> Comparison:
    poi = {BETTER: (0.8, 0.6, 0.95), WORSE: (0.2, 0.05, 0.4), NO_DIFFERENCE: (0.5, 0.2, 0.8)}
    iqm = Estimate(1.0, 0.5, 1.5, 10)
    return Comparison("M-PAC", "A2C", "final_score", iqm, iqm, Estimate(*poi[relation], 10))


@pytest.mark.parametrize(
    ("relation", "mpac", "outcome"),
    [
        (BETTER, (110, 105, 115), "beats"),  # better than our A2C, interval above PPO's 100
        (BETTER, (102, 95, 110), "ties"),  # its interval holds PPO's number
        (NO_DIFFERENCE, (110, 105, 115), "ties"),
        (BETTER, (90, 85, 95), "loses"),  # below PPO
        (WORSE, (110, 105, 115), "loses"),  # worse than our A2C
    ],
)
def test_an_ale_game_is_won_only_against_both_baselines(relation, mpac, outcome):
    assert rep.ale_outcome(_comparison(relation), Estimate(*mpac, 10), ppo=100.0) == outcome


def _compared(relation: str, gap: float) -> Compared:
    c = _comparison(relation)
    return Compared(dataclasses.replace(c, x_iqm=Estimate(1.0 + gap, 0.5, 1.5, 10)), (10, 10))


@pytest.mark.parametrize(
    ("early", "late", "holds"),
    [
        ((BETTER, 10.0), (BETTER, 2.0), True),
        ((BETTER, 1.0), (BETTER, 2.0), False),  # the gain grows late
        ((NO_DIFFERENCE, 10.0), (WORSE, -2.0), False),  # no detectable early gain
    ],
)
def test_an_early_gain_needs_a_better_start_and_a_larger_gap_early(early, late, holds):
    facts = {"early": _compared(*early), "late": _compared(*late)}
    found = rep.rule_early_gain(claims_data.EarlyGain("t", "early", "late"), facts, None)
    assert found.holds is holds and found.values["gap_early"] == early[1]


def test_every_declared_part_and_measure_has_its_function_and_renderer():
    for claim in claims_data.CLAIMS:
        for m in claim.facts.values():
            assert type(m) in rep.MEASURES, type(m)
        for p in (*claim.parts, *(g.rule for g in claim.gates)):
            assert type(p) in rep.RULES and type(p).__name__ in render.FOUND, type(p)


def test_scale_gate_and_ale_tally_read_the_runs(cache):
    ctx = rep.load_context(cache, SWEEPS, PUBLISHED)
    assert rep.rule_at_scale(claims_data.AtScale("t", "fig1a"), {}, ctx).holds
    assert not rep.rule_at_scale(claims_data.AtScale("t", "table1"), {}, ctx).holds
    facts = {"games": rep.MEASURES[claims_data.EachEnv](claims_data.CLAIM_ALE.facts["games"], ctx)}
    paper = claims_data.CLAIM_ALE.parts[0]
    found = rep.rule_ale_tally(paper, facts, ctx)
    # synthetic ALE scores are ~100 and alike for both algos: below PPO but on Pong (20.7),
    # where no difference against our A2C makes it a tie
    assert not found.holds and found.values["found"] == {"beats": 0, "ties": 1, "loses": 6}
    assert found.values["games"][list(ctx.plan.sweeps["table1"].envs).index("pong")] == "ties"
    lost = dataclasses.replace(paper, expected=(("beats", 0), ("ties", 1), ("loses", 6)))
    assert rep.rule_ale_tally(lost, facts, ctx).holds
    # the paper's own tie is read from its Table 1, not typed: the lower game closest to the best
    published = rep.measure_published(claims_data.PublishedTally(), ctx)
    assert (published["higher"], published["lower"]) == (3, 4)
    assert published["tie"] == "Pong (20.41 against PPO's 20.7)"


def test_too_few_seeds_leave_a_claim_pending_and_say_which(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed in range(6):
        shutil.rmtree(results / "paper" / "runs" / "pendulum" / "mpac-conserve" / f"seed{seed}")
    found = claims(results)
    assert found[3].verdict == PENDING and not found[3].parts
    assert {"env": "pendulum", "variant": "mpac-conserve", "n": 4, "seeds": 10} in found[3].pending
    assert found[2].verdict == SUPPORTED  # Fig. 1a does not read that group


def test_lambda_rule_counts_epochs_against_the_violation():
    m = pd.DataFrame(
        {
            "lambda/k": [0.0, 0.1, 0.2, 0.1, 0.1, 0.0],
            "violation/k": [np.nan, 2.0, 2.0, 0.5, 0.5, 0.5],  # epoch 4: lambda should fall
            "threshold/k": 1.0,
        }
    )

    class Run:
        metrics = m

    assert rep.lambda_follows_violation(Run, "k") == (4, 5)


def test_comparisons_name_better_worse_and_no_difference(cache):
    ctx = rep.load_context(cache, SWEEPS, PUBLISHED)
    fast = ctx.group("fig1b", "pendulum", "mpac")
    slow = ctx.group("fig1b", "pendulum", "a2c")
    assert compare(fast, slow, area("all")).relation == BETTER
    assert compare(slow, fast, area("all")).relation == WORSE
    assert compare(fast, fast, area("all")).relation == NO_DIFFERENCE
    assert learned(slow).relation == BETTER
    assert learned(ctx.group("table1", "pong", "a2c")).relation != BETTER


def test_report_is_written_whole_with_its_figures_and_rebuilds_byte_for_byte(cache, tmp_path):
    out = tmp_path / "paper" / "REPRODUCTION.md"
    paths = rep.make_report(out, cache, SWEEPS, PUBLISHED, BEFORE)
    text = out.read_text()
    figures = {p.name for p in paths if p.suffix == ".png"}
    drawn = {"fig1a", "fig1b", "fig1b_acrobot", "fig2", "peer_pendulum", "peer_atari"}
    drawn |= {"robustness"}  # the study's grid of verdicts
    assert {f"{name}.png" for name in drawn} <= figures
    for name in figures:  # every figure the report draws is linked from it
        assert f"](reproduction/{name})" in text
    assert "## Did the verdicts move with the rerun? (issue 15)" in text
    assert "No precision evidence under results/bench/" in text  # none in the synthetic cache
    # the paired rule's own error rate, by simulation, beside its definition
    rate = false_positive_rate("paired", 10)
    assert f"{rate:.1%} of trials at n = 10, against a nominal 5%" in text
    floor = wilcoxon_p(np.arange(1.0, claims_data.MIN_SEEDS + 1))  # every pair one way: its least p
    assert f"cannot go below 2 / 2^{claims_data.MIN_SEEDS} = {floor:.3g})" in text
    verdicts_moved = json.loads((out.parent / "reproduction" / "moved.json").read_text())
    assert [c["moved"] for c in verdicts_moved] == [True, True, True, False, False, True]
    assert "| 3 | Entropy and conserve" in text and "**supported**" in text
    assert "## Table 1, ours beside the paper's" in text and "2495.22" in text
    computed = json.loads((out.parent / "reproduction" / "claims.json").read_text())
    assert [c["verdict"] for c in computed] == [SUPPORTED] * 3 + [NOT_TESTABLE] * 2 + [SUPPORTED]
    reward = computed[0]["parts"][2]["values"]["comparisons"][0]
    assert reward["relation"] == BETTER and reward["poi"]["low"] > 0.5
    assert reward["paired"]["relation"] == BETTER and reward["paired"]["non_inferior"]
    assert reward["primary_relation"] == BETTER
    assert "`synthetic` (" in text  # the runs' code versions
    rep.make_report(out, cache, SWEEPS, PUBLISHED)
    assert out.read_text() == text
    assert not list(out.parent.glob(".*tmp*"))


def test_the_report_names_the_code_versions_its_runs_were_made_at(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for summary in results.glob("*/runs/*/*/seed*/summary.json"):
        s = json.loads(summary.read_text())
        summary.write_text(json.dumps({**s, "code_version": "c0-dirty"}))
    out = tmp_path / "paper" / "REPRODUCTION.md"
    rep.make_report(out, results, SWEEPS, PUBLISHED)
    text = out.read_text()
    assert "`c0-dirty` (" in text and "Every run read carries the identity marker" in text


# -- Acrobot beside claim 3, the entropy bound, the ALE peer check -----------------------------


def test_acrobot_is_a_reading_beside_claim_3_not_part_of_its_verdict(cache, tmp_path):
    import shutil

    acrobot = claims(cache)[3].facts["acrobot"]
    assert not acrobot["pending"] and len(acrobot["rows"]) == 3
    assert {c.comparison.y for c in acrobot["rows"]} == {"A2C, acrobot"}
    # the synthetic Acrobot runs do not depend on the variant: the arms are equal seed for seed
    assert all(c.relation == IDENTICAL and c.paired.same == 10 for c in acrobot["rows"])
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed in range(6):
        shutil.rmtree(results / "paper" / "runs" / "acrobot" / "mpac-conserve" / f"seed{seed}")
    claim = claims(results)[3]
    assert claim.verdict == SUPPORTED and not claim.pending  # the Pendulum verdict stands
    waiting = claim.facts["acrobot"]
    assert waiting["rows"] == []
    assert {"env": "acrobot", "variant": "mpac-conserve", "n": 4, "seeds": 10} in waiting["pending"]
    section = "\n".join(
        render.claim_section(claim, claims_data.CLAIM_ENTROPY_CONSERVE_PENDULUM, [])
    )
    assert "pending: runs missing (acrobot / mpac-conserve: 4 of 10 seeds finished)" in section


def test_entropy_bound_is_read_from_the_configs(cache, tmp_path):
    """Threshold and action count come from each variant's composed config: Breakout's 4 actions
    (log 4 = 1.39) leave the ALE threshold 1.5 no room, Acrobot's 3 the classic 2.0; a threshold
    below log |A| binds."""
    import shutil

    found = claims(cache)
    ale = found[5].facts["entropy"]
    assert ale["unbound"] == ["breakout"]
    assert ale["envs"]["breakout"] == pytest.approx(
        {"threshold": 1.5, "actions": 4, "bound": np.log(4), "binds": False}
    )
    assert ale["envs"]["ms_pacman"]["actions"] == 9 and ale["envs"]["ms_pacman"]["binds"]
    pendulum = found[3].facts["bound"]["envs"]["pendulum"]
    assert (pendulum["actions"], pendulum["threshold"], pendulum["binds"]) == (11, 2.0, True)
    assert found[3].facts["acrobot_bound"]["unbound"] == ["acrobot"]
    sweeps = tmp_path / "sweeps"
    shutil.copytree(SWEEPS, sweeps)
    path = sweeps / "fig1b_acrobot.yaml"
    data = yaml.safe_load(path.read_text())
    low = {"id": "mpac-entropy-low", "label": "M-PAC (entropy 1.0)", "algo": "mpac"}
    low |= {"preferences": ["entropy"], "overrides": ["preferences.entropy.threshold=1.0"]}
    data["variants"].append(low)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    ctx = rep.load_context(cache, sweeps, PUBLISHED)
    bound = rep.measure_entropy_bound(claims_data.EntropyBound("fig1b_acrobot", low["id"]), ctx)
    assert bound["unbound"] == [] and bound["envs"]["acrobot"]["threshold"] == 1.0
    assert "can never bind" not in render.unbound_text(bound)
    assert "on acrobot the entropy threshold 2 is above log 3 = 1.10" in render.unbound_text(
        found[3].facts["acrobot_bound"]
    )


def _peer(checks: list[dict], artefact: str) -> dict:
    (check,) = [c for c in checks if c["artefact"] == artefact]
    return check


def test_the_ale_peer_check_waits_for_its_runs_and_checks_learning_paired(cache, tmp_path):
    import shutil

    atari = _peer(rep.peer_checks(rep.load_context(cache, SWEEPS, PUBLISHED)), "peer_atari")
    assert atari["scale"] == "medium" and [e["env"] for e in atari["envs"]] == [
        "seaquest",
        "ms_pacman",
    ]
    for e in atari["envs"]:
        assert [c.comparison.score for c in e["against"]] == [
            "final_score",
            "area_last10",
            "area_all",
        ]
        assert all(c.n == (5, 5) for c in e["against"])
        # learned: final against step 0 of the same runs, paired (nothing learns on synthetic ALE)
        assert all(c.paired is not None and c.relation != BETTER for c in e["learned"])
    # the budget in agent steps: 100 epochs x 625 steps x 16 envs
    assert atari["budget"].startswith("100 epochs x 625 steps x 16 envs = 1M env steps")
    pendulum = _peer(rep.peer_checks(rep.load_context(cache, SWEEPS, PUBLISHED)), "peer_pendulum")
    assert all(c.relation == BETTER and c.paired for c in pendulum["envs"][0]["learned"])
    # "learned" on a paired p above 0.05 says it is weak evidence (as the tables' "(weak)")
    for c in pendulum["envs"][0]["learned"]:
        c.paired = dataclasses.replace(c.paired, p=0.0625)
    assert "ours on pendulum: learned (weak evidence: Wilcoxon p = 0.062)" in render.peer_block(
        pendulum
    )
    # at its floor, 2 / 2^n (above 0.05 up to n = 5), the p says that every seed improved
    for c in pendulum["envs"][0]["learned"]:
        five = dataclasses.replace(c.paired.diff, n=5)
        c.paired = dataclasses.replace(c.paired, p=2 / 2**5, diff=five)
    text = render.peer_block(pendulum)
    floor = "learned (all 5 seeds ended above their step 0; Wilcoxon p = 0.062, its floor)"
    assert f"ours on pendulum: {floor}" in text
    assert text.count("cannot go below 2 / 2^5 = 0.062, which is above 0.05") == 1
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    shutil.rmtree(results / "medium" / "runs" / "seaquest" / "sb3-a2c" / "seed0")
    atari = _peer(rep.peer_checks(rep.load_context(results, SWEEPS, PUBLISHED)), "peer_atari")
    seaquest, ms_pacman = atari["envs"]
    assert seaquest["pending"] == [{"env": "seaquest", "variant": "sb3-a2c", "n": 4, "seeds": 5}]
    assert not seaquest["against"] and not ms_pacman["pending"] and ms_pacman["against"]
    text = render.peer_block(atari)
    assert "seaquest: pending: runs missing (seaquest / sb3-a2c: 4 of 5 seeds finished)" in text
    assert "ours on ms_pacman: did not learn measurably" in text
    # ours trains ALE in bf16, SB3 in fp32: said where both sides have runs, and only there
    assert "different precisions on ms_pacman (ours bf16, SB3 fp32)" in text
    assert "different precisions" not in render.peer_block(pendulum)
    # the error rate of the unpaired rule at the seeds compared (5 a side here, 10 on Pendulum)
    rate = false_positive_rate("poi", 5)
    assert ms_pacman["error_rate"] == rate and "At n = 5 seeds a side" in text
    assert f"different {rate:.1%} of the time" in text
    assert "At n = 10 seeds a side" in render.peer_block(pendulum)


# -- did the verdicts move (issue 15) -------------------------------------------------------------


def _states(row: dict) -> tuple[str, str]:
    return row["before"]["state"], row["after"]["state"]


def test_the_verdicts_before_the_rerun_are_the_saved_commits(cache):
    saved = moved.load_before(BEFORE)
    assert saved["made_from"]["commit"].startswith("e84dc7a")
    assert [c["number"] for c in saved["claims"]] == [c.number for c in claims_data.CLAIMS]
    same = moved.compare_verdicts(saved["claims"], saved["claims"], list(claims_data.CLAIMS))
    assert [c["moved"] for c in same] == [False] * 6
    assert all(r["moved"] is False for c in same for r in c["parts"])


def test_before_is_judged_by_todays_rules_so_that_only_runs_can_move_a_verdict(cache, tmp_path):
    """`python -m mpac.report before` judges a results tree by the current rules: on the very runs
    the report reads, nothing moves; the section names the rules' digest, and says so when the
    rules changed since."""
    from mpac.report.__main__ import main

    out = tmp_path / "before.json"
    assert main(["before", "--results", str(cache), "--out", str(out)]) == 2  # no --commit
    assert not out.exists()
    args = ["before", "--results", str(cache), "--commit", "abc1234", "--out", str(out)]
    args += ["--sweeps", str(SWEEPS), "--published", str(PUBLISHED)]
    assert main(args) == 0
    saved = moved.load_before(out)
    assert saved["made_from"]["rules"] == rep.rules_digest()
    report = tmp_path / "paper" / "REPRODUCTION.md"
    rep.make_report(report, cache, SWEEPS, PUBLISHED, out)
    verdicts = json.loads((report.parent / "reproduction" / "moved.json").read_text())
    assert not any(c["moved"] for c in verdicts)
    assert not any(r["moved"] for c in verdicts for r in c["parts"])
    text = report.read_text()
    assert f"by the rules of digest {rep.rules_digest()}, today's" in text
    assert "git archive abc1234 results" in text
    stale = moved.before_text(saved["made_from"], "0" * 12)
    assert f"not today's ({'0' * 12}): remake the file with that command" in stale
    # the committed file is judged by today's rules too
    committed = moved.load_before(BEFORE)["made_from"]
    assert committed["rules"] == rep.rules_digest(), (
        f"the verdict rules changed: remake {BEFORE.name} with `{committed['command']}`"
    )


def test_each_verdict_and_part_says_whether_it_moved_with_its_numbers(cache, tmp_path):
    import shutil

    before = moved.load_before(BEFORE)["claims"]
    after = rep.to_json(list(claims(cache).values()))
    found = {
        c["number"]: c for c in moved.compare_verdicts(before, after, list(claims_data.CLAIMS))
    }
    one = found[1]
    assert (one["before"], one["after"], one["moved"]) == (NOT_SUPPORTED, SUPPORTED, True)
    held = one["parts"][0]
    assert _states(held) == ("does not hold", "holds") and held["moved"]
    assert "M-PAC (conserve) / conserve 44%" in held["before"]["numbers"]
    assert "M-PAC (conserve) / conserve 96%" in held["after"]["numbers"]
    # claim 4: before, the second gate failed (constraints); now the first (nothing learned)
    gates = found[4]["parts"][:2]
    assert _states(gates[0]) == ("holds", "does not hold") and gates[0]["moved"]
    assert _states(gates[1])[1] == "not reached (an earlier gate failed)"
    assert "no detectable difference" in gates[0]["after"]["numbers"]
    assert found[4]["moved"] is False  # not testable both times, for other reasons
    assert found[5]["moved"] is False
    assert (
        "table1 at small scale, 0.38% of the paper's steps"
        in found[5]["parts"][0]["after"]["numbers"]
    )
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed in range(6):
        shutil.rmtree(results / "paper" / "runs" / "pendulum" / "mpac-conserve" / f"seed{seed}")
    waiting = rep.to_json(list(claims(results).values()))
    found = {
        c["number"]: c for c in moved.compare_verdicts(before, waiting, list(claims_data.CLAIMS))
    }
    assert found[3]["after"] == PENDING and found[3]["moved"] is None
    assert all(r["after"]["state"] == "pending" and r["moved"] is None for r in found[3]["parts"])
    made_from = {"file": "f", "commit": "e84dc7a8"}
    midway = {"read": 40, "left_out": 260}
    text = moved.section(list(found.values()), made_from, midway)
    assert "| 3 | not supported | pending: runs missing | not yet known |" in text
    assert "reads 40 runs, each of the identity the current code computes and leaves out 260" in (
        text
    )
    assert "The committed runs are being remade" in text
    # every run read is the current code's and none is left out: the rerun is over
    done = {"read": 300, "left_out": 0}
    assert "The committed runs were remade" in moved.section(list(found.values()), made_from, done)


# -- the precision evidence (issue 14) ------------------------------------------------------------


def test_the_precision_section_reads_the_bench_files(tmp_path):
    import shutil

    found = precision.load(BENCH)
    assert found["runs"] == 40 and found["envs"] == ["ms_pacman", "seaquest"]
    assert all(r["no_difference"] for r in found["rows"])
    committed = pd.read_csv(BENCH / "precision_ale.csv")
    text = precision.section(found, figure_name="precision_ale")
    assert "**no detectable difference** on either score of any game (40 of 40 runs)" in text
    assert "at commit 3b3f0a4, with the old seeding" in text
    row = committed.iloc[0]
    assert render.fmt(row["diff"]) in text and render.fmt(row["diff_low"]) in text
    assert "](reproduction/precision_ale.png)" in text
    figure = precision.figure(found, tmp_path / "precision_ale.png")
    assert figure.stat().st_size > 5000
    # an interval of P(bf16 > fp32) above 0.5 is a detectable difference, whatever the csv says
    bench = tmp_path / "bench"
    shutil.copytree(BENCH, bench)
    changed = committed.copy()
    changed.loc[3, ["p_low", "p_high"]] = [0.6, 0.9]
    changed.to_csv(bench / "precision_ale.csv", index=False)
    text = precision.section(precision.load(bench))
    assert "**a detectable difference** on seaquest / final" in text
    assert precision.load(tmp_path / "nowhere") is None


def test_a_part_text_reads_its_own_numbers_before_any_run_is_read():
    """A claim with no result yet (every group pending) still prints 90%, not {min_share:.0%}."""
    held = claims_data.HeldThroughout("within {min_share:.0%} of epochs for {x}", "constraints")
    assert rep.template_text(held) == "within 90% of epochs for {x}"
    odd = claims_data.HeldThroughout("{unknown:.0%} of epochs", "constraints")
    assert rep.template_text(odd) == "{unknown:.0%} of epochs"
    texts = [t for c in claims_data.CLAIMS for t in rep.part_texts(c, [])]
    assert not any("min_share" in t for t in texts)


def test_the_report_names_the_runs_resumed_from_a_checkpoint(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    assert rep.resumed_runs(rep.load_context(results, SWEEPS, PUBLISHED)) == "none"
    for seed in (3, 1):
        path = results / "paper" / "runs" / "pendulum" / "a2c" / f"seed{seed}" / "summary.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), "resumed": True}))
    # a2c on pendulum at paper scale is read by several artefacts: each run counts once
    assert rep.resumed_runs(rep.load_context(results, SWEEPS, PUBLISHED)) == (
        "2: `paper/pendulum/a2c` seeds 1,3"
    )
