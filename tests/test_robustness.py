"""The robustness study: the readings' groups stand in for the baseline's, the sweep runs exactly
the readings' variants with their overrides, and on synthetic runs a reading that changes a
verdict makes a claim not robust while one that does not leaves it robust.

The synthetic runs are those of tests/test_reproduction.py, with each reading's runs a copy of the
baseline variant's they stand in for: no reading changes anything until a test edits its runs.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf

from mpac.config import compose_config
from mpac.plan.sweeps import Cell, SweepError, load_sweeps, train_overrides
from mpac.report import verdicts as v
from mpac.report.claims import CLAIMS, Group, groups_in, swap_groups
from mpac.report.study import (
    NOT_ROBUST,
    NOT_RUN,
    READINGS,
    ROBUST,
    STUDY,
    Reading,
    decisive,
    studied_artefacts,
    study,
)  # fmt: skip
from tests.test_reproduction import PUBLISHED, SWEEPS, write_run

CLAIM = {c.number: c for c in CLAIMS}
READING = {r.id: r for r in READINGS}


def uncovered(claim, reading: Reading, plan) -> list[Group]:
    """The groups the claim's verdict reads that the reading changes (an algo or a preference
    it ``alters``) but neither runs nor keeps: a claim the reading re-evaluates must have none."""
    runs, kept = dict(reading.runs), dict(reading.kept)
    alters = set(reading.alters)
    return [g for g in groups_in(decisive(claim).facts)
            if g.env == "pendulum" and g.variant not in runs and g.variant not in kept
            and {plan.variant(g.variant).algo, *plan.variant(g.variant).preferences} & alters]


def test_a_reading_swaps_in_its_own_groups_and_keeps_the_ones_it_does_not_change():
    swapped = groups_in(swap_groups(decisive(CLAIM[2]), READING["split-unscaled"].substitute).facts)
    arms = ("a2c", "mpac-all", "mpac-all-no-gail", "mpac-all-no-reference")
    assert set(swapped) == {Group(STUDY, f"{x}-split-unscaled") for x in arms}
    # conserve's eta changes only the variants with conserve: A2C and M-PAC (entropy) stay
    swapped = groups_in(swap_groups(decisive(CLAIM[3]), READING["eta1e-3"].substitute).facts)
    assert set(swapped) == {Group("fig1b", "a2c"), Group("fig1b", "mpac-entropy"),
                            Group(STUDY, "mpac-eta1e-3"),
                            Group(STUDY, "mpac-conserve-eta1e-3")}  # fmt: skip


def test_only_the_facts_that_decide_a_claim_are_re_evaluated():
    assert set(decisive(CLAIM[2]).facts) == {"faster", "bc_only", "gail_only", "no_ref_early",
                                             "no_ref_late"}  # fmt: skip
    # claim 3's verdict reads the comparisons and whether each preference acted; Acrobot is ours
    assert set(decisive(CLAIM[3]).facts) == {"ec", "e", "c", "weight_ec", "weight_e", "weight_c"}
    assert all(not p.ours for p in decisive(CLAIM[1]).parts)


def test_every_re_evaluated_claim_reads_only_runs_its_reading_has_or_keeps():
    plan = load_sweeps(SWEEPS)
    for reading in READINGS:
        for number in reading.claims:
            assert uncovered(CLAIM[number], reading, plan) == [], (reading.id, number)
    # a reading without M-PAC (conserve)'s runs leaves claim 3 reading a group it changes
    eta = READING["eta1e-3"]
    short = Reading(**{**eta.__dict__, "runs": eta.runs[:1] + eta.runs[2:]})
    assert uncovered(CLAIM[3], short, plan) == [Group("fig1b", "mpac-conserve")]
    # and claim 2, which reads Fig. 1a's arms that the eta readings do not rerun
    assert uncovered(CLAIM[2], eta, plan) != [] and 2 not in eta.claims
    assert studied_artefacts() == ["fig1a", "fig1b", "fig1b_acrobot", "fig2"]


# What each reading's variants compose to, beside their baseline's (mpac.train's resolved
# config): exactly these keys differ, with these values.
COMPOSED = {
    "split-unscaled": {"env.shared_trunk": False, "env.hparams.reward_scale": 1.0,
                       "algo.reward_scale": 1.0},  # fmt: skip
    "eta1e-3": {"preferences.conserve.eta": 0.001},
    "eta1e-1": {"preferences.conserve.eta": 0.1},
    "nobonus": {"algo.entropy_coef": 0.0},
    "gail-positive": {"preferences.gail.violation": "positive"},
    "lambda-lr1e-3": {"algo.lambda_lr": 0.001},
    "bins5": {"env.torque_bins": 5},
    "bins21": {"env.torque_bins": 21},
    # only a PID run's config holds the update's keys (an SGD run's is as before the option)
    "pid": {"algo.multiplier": "pid", "algo.pid.kp": 250.0, "algo.pid.ki": 0.01,
            "algo.pid.kd": 0.0, "algo.pid.ema": 0.99, "algo.pid.setpoint": 0.9},
}


def _flat(value: dict, prefix: str = "") -> dict:
    out = {}
    for key, item in value.items():
        name = f"{prefix}{key}"
        out.update(_flat(item, f"{name}.") if isinstance(item, dict) else {name: item})
    return out


def _composed(plan, variant) -> dict:
    demos = "demos.npz" if variant.needs_demos else None
    args = train_overrides(Cell("pendulum", variant, 0), "paper", plan.budget("pendulum", "paper"),
                           demos)  # fmt: skip
    return _flat(OmegaConf.to_container(compose_config([*args, "run_dir=composed"]), resolve=True))


def test_the_sweep_runs_exactly_the_readings_variants_with_their_overrides():
    plan = load_sweeps(SWEEPS)
    sweep = plan.sweeps[STUDY]
    assert sweep.reproduce_at == "paper" and sweep.seeds["paper"] == (0, 1, 2, 3, 4)
    study_runs = {g.variant: (r, base) for r in READINGS for base, g in r.runs
                  if g.artefact == STUDY}  # fmt: skip
    assert {x.id for x in sweep.variants} == set(study_runs)
    assert len(sweep.cells("paper")) == 195
    for variant in sweep.variants:
        reading, base_id = study_runs[variant.id]
        base = plan.variant(base_id)
        assert variant.overrides == base.overrides + reading.overrides, variant.id
        ours, baseline = _composed(plan, variant), _composed(plan, base)
        assert {k: ours[k] for k in ours if ours[k] != baseline.get(k)} == COMPOSED[reading.id]


# -- verdicts on synthetic runs ------------------------------------------------------------------


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """Every Pendulum baseline run on seeds 0-9, and each reading's runs as copies of the
    baseline runs they stand in for, on the study's seeds."""
    results = tmp_path_factory.mktemp("robustness") / "results"
    plan = load_sweeps(SWEEPS)
    for name in ("fig1a", "fig1b", "fig2"):
        sweep = plan.sweeps[name]
        for cell in sweep.cells("paper"):
            write_run(results, "paper", cell.env, cell.variant, cell.seed, sweep.budgets["paper"])
    for reading in READINGS:
        for base, group in reading.runs:
            for seed in range(5):
                src = results / "paper" / "runs" / "pendulum" / base / f"seed{seed}"
                dst = results / "paper" / "runs" / group.env / group.variant / f"seed{seed}"
                shutil.copytree(src, dst)
                summary = json.loads((dst / "summary.json").read_text())
                (dst / "summary.json").write_text(json.dumps(summary | {"env": group.env}))
    return results


def _study(results: Path):
    return study(v.load_context(results, SWEEPS, PUBLISHED))


def test_readings_that_change_nothing_leave_every_claim_robust(cache):
    found = _study(cache)
    assert [r.claim for r in found.rows] == [1, 2, 3, 6] and found.seeds == (0, 1, 2, 3, 4)
    for row in found.rows:
        assert row.on_seeds.verdict == row.baseline.verdict, row.claim
        assert row.robust == ROBUST and row.seeds_suffice, row.claim
        for cell in row.cells:
            run = row.claim in READING[cell.reading].claims
            assert (cell.verdict == row.on_seeds.verdict) if run else cell.verdict == NOT_RUN
            assert cell.changes is (False if run else None)


def test_a_reading_that_changes_a_verdict_makes_the_claim_not_robust(cache, tmp_path):
    """Under (d), M-PAC (all four) learns like A2C: claim 2 changes under that reading only."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    runs = results / "paper" / "runs" / "pendulum"
    for seed in range(5):
        m = pd.read_csv(runs / "mpac-all-gail-positive" / f"seed{seed}" / "metrics.csv")
        a2c = pd.read_csv(runs / "a2c" / f"seed{seed}" / "metrics.csv")
        m["eval_return_mean"] = a2c["eval_return_mean"]
        m.to_csv(runs / "mpac-all-gail-positive" / f"seed{seed}" / "metrics.csv", index=False)
    (row,) = [r for r in _study(results).rows if r.claim == 2]
    (cell,) = [c for c in row.cells if c.reading == "gail-positive"]
    assert cell.changes and row.robust == NOT_ROBUST
    assert all(not c.changes for c in row.cells if c.reading != "gail-positive")


def test_the_study_refuses_seeds_it_has_no_runs_of(cache):
    with pytest.raises(SweepError, match="runs seeds 0-4"):
        study(v.load_context(cache, SWEEPS, PUBLISHED), seeds=(0, 7))
