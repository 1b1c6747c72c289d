"""The reproduction report: rliable's metrics, and verdicts that follow from synthetic runs.

The runs are written for every cell of the real sweeps at their ``reproduce_at`` scale, with
curves chosen so that each claim's answer is known: on Pendulum every M-PAC variant learns faster
than A2C, removing reference slows early learning and removing GAIL late learning, the GAIL
multiplier overtakes BC's, and multipliers follow projected gradient ascent; on ALE nothing learns.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from rliable import metrics
from scipy import stats as scipy_stats

from mpac.plan.sweeps import load_sweeps
from mpac.report import reproduction as rep
from mpac.report.scores import (
    BETTER,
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
    iqm,
    iqm_ci,
    poi_ci,
    probability_of_improvement,
)

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps"
PUBLISHED = ROOT / "paper" / "published_table1.csv"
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
    """Violated early, satisfied after: lambda rises, then falls back to 0."""
    c = THRESHOLD[pref]
    t = np.arange(epochs + 1)
    if pref == "entropy":
        return np.full(epochs + 1, 0.5 * c)  # never violated: lambda stays 0
    if pref == "gail":  # violated later and for longer: lambda climbs late, stays above BC's
        return np.where((t >= 2 * epochs // 5) & (t < 17 * epochs // 20), 1.4 * c, 0.9 * c)
    return np.where(t < epochs // 5, 1.5 * c, 0.8 * c)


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
    (run / "config.yaml").write_text(yaml.safe_dump({"env": {"name": env, "num_envs": num_envs}}))


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    results = tmp_path_factory.mktemp("reproduction") / "results"
    plan = load_sweeps(SWEEPS)
    for sweep in plan.sweeps.values():
        scale = sweep.reproduce_at
        for cell in sweep.cells(scale):
            write_run(results, scale, cell.env, cell.variant, cell.seed, sweep.budgets[scale])
    return results


def claims(results: Path) -> dict[int, rep.Claim]:
    ctx = rep.load_context(results, SWEEPS)
    from mpac.report.table import load_published

    made = [make(ctx) for make in rep.CLAIMS] + [rep.claim_ale(ctx, load_published(PUBLISHED))]
    return {c.number: c for c in made}


def test_verdicts_follow_the_runs(cache):
    found = claims(cache)
    for number in (1, 2, 3):
        assert found[number].verdict == rep.SUPPORTED, (number, found[number].why)
    assert found[4].verdict == rep.NOT_TESTABLE  # nothing learned: nothing to accelerate
    assert found[5].verdict == rep.NOT_TESTABLE and "0 of 7 games" in found[5].why
    assert "3 higher, 4 lower" in found[5].evidence[0]  # the paper's own Table 1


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
    assert claim.verdict == rep.NOT_SUPPORTED
    assert "M-PAC (entropy) learns faster than A2C" in claim.why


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
    assert claim.verdict == rep.NOT_SUPPORTED
    assert "no group ends worse than A2C" in claim.why and "worse: M-PAC (conserve)" in claim.why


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


def test_too_few_seeds_leave_a_claim_pending_and_say_which(cache, tmp_path):
    import shutil

    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed in range(6):
        shutil.rmtree(results / "paper" / "runs" / "pendulum" / "mpac-conserve" / f"seed{seed}")
    found = claims(results)
    assert found[3].verdict == rep.PENDING
    assert "mpac-conserve: 4 of 10 seeds finished" in found[3].why
    assert found[2].verdict == rep.SUPPORTED  # Fig. 1a does not read that group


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
    ctx = rep.load_context(cache, SWEEPS)
    fast = ctx.group("fig1b", "pendulum", "mpac")
    slow = ctx.group("fig1b", "pendulum", "a2c")
    assert compare(fast, slow, area("all")).relation == BETTER
    assert compare(slow, fast, area("all")).relation == WORSE
    assert compare(fast, fast, area("all")).relation == NO_DIFFERENCE
    assert learned(slow).relation == BETTER
    assert learned(ctx.group("table1", "pong", "a2c")).relation != BETTER


def test_report_is_written_whole_with_its_figures_and_rebuilds_byte_for_byte(cache, tmp_path):
    out = tmp_path / "paper" / "REPRODUCTION.md"
    paths = rep.make_report(out, cache, SWEEPS, PUBLISHED)
    text = out.read_text()
    figures = {p.name for p in paths if p.suffix == ".png"}
    assert {"fig1a.png", "fig1b.png", "fig2.png", "peer_pendulum.png", "peer_atari.png"} <= figures
    for name in figures:  # every figure the report draws is linked from it
        assert f"](reproduction/{name})" in text
    assert "| 3 | Entropy and conserve" in text and "**supported**" in text
    assert "## Table 1, ours beside the paper's" in text and "2495.22" in text
    rep.make_report(out, cache, SWEEPS, PUBLISHED)
    assert out.read_text() == text
    assert not list(out.parent.glob(".*tmp*"))
