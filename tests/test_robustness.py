"""The robustness study (issue 16): the readings' groups stand in for the baseline's, the sweep
runs exactly the readings' variants with their overrides, and on synthetic runs a reading that
flips a verdict makes a claim not robust while one that does not leaves it robust.

The synthetic runs are those of tests/test_reproduction.py (every claim on Pendulum supported),
with each reading's runs a copy of the baseline variant's they stand in for: no reading changes
anything until a test edits its runs.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf

from mpac.config import compose_config
from mpac.plan.sweeps import Cell, load_sweeps, train_overrides
from mpac.report import render
from mpac.report import reproduction as rep
from mpac.report import robustness as rob
from mpac.report.claims import CLAIMS, NOT_SUPPORTED, PENDING, SUPPORTED, Group
from mpac.report.readings import (
    NOT_ROBUST,
    NOT_RUN,
    READINGS,
    ROBUST,
    STUDY,
    UNDECIDED,
    UNTESTED,
    Reading,
    decisive,
    groups_in,
    studied_artefacts,
)
from tests.test_reproduction import PUBLISHED, SWEEPS, write_run

CLAIM = {c.number: c for c in CLAIMS}
READING = {r.id: r for r in READINGS}


# -- the substitution ----------------------------------------------------------------------------


def test_a_reading_swaps_in_its_own_groups_and_keeps_the_ones_it_does_not_change():
    swapped = groups_in(rep.substituted(CLAIM[2], READING["split-unscaled"]).facts)
    assert set(swapped) == {
        Group(STUDY, f"{v}-split-unscaled")
        for v in ("a2c", "mpac-all", "mpac-all-no-gail", "mpac-all-no-reference")
    }
    # conserve's eta changes only the variants with conserve: A2C and M-PAC (entropy) stay
    swapped = groups_in(rep.substituted(CLAIM[3], READING["eta1e-3"]).facts)
    assert set(swapped) == {
        Group("fig1b", "a2c"),
        Group("fig1b", "mpac-entropy"),
        Group(STUDY, "mpac-eta1e-3"),
        Group(STUDY, "mpac-conserve-eta1e-3"),
        Group(STUDY, "mpac-all-eta1e-3"),  # the largest entropy lambda reads Fig. 2's runs
    }
    # Acrobot: another sweep's runs, on another env; Fig. 2's M-PAC (all four) is kept
    swapped = groups_in(rep.substituted(CLAIM[3], READING["acrobot"]).facts)
    assert Group("fig1b_acrobot", "mpac-conserve", "acrobot") in swapped
    assert Group("fig2", "mpac-all") in swapped and Group("fig1b", "a2c") not in swapped


def test_only_the_facts_that_decide_a_claim_are_re_evaluated():
    facts = decisive(CLAIM[2]).facts
    assert set(facts) == {"faster", "bc_only", "gail_only", "no_ref_early", "no_ref_late", "gaps"}
    assert "no_entropy" not in facts  # evidence only: its runs need not be rerun
    assert set(decisive(CLAIM[3]).facts) == {"ec", "e", "c", "largest"}


def test_every_re_evaluated_claim_reads_only_runs_its_reading_has_or_keeps():
    plan = load_sweeps(SWEEPS)
    for reading in READINGS:
        for number in reading.claims:
            assert rep.uncovered(CLAIM[number], reading, plan) == [], (reading.id, number)
    # a reading without M-PAC (conserve)'s runs leaves claim 3 reading a group it changes
    eta = READING["eta1e-3"]
    short = Reading(**{**eta.__dict__, "runs": eta.runs[:1] + eta.runs[2:]})
    assert rep.uncovered(CLAIM[3], short, plan) == [Group("fig1b", "mpac-conserve")]
    assert studied_artefacts() == ["fig1a", "fig1b", "fig1b_acrobot", "fig2"]


# -- the sweep -----------------------------------------------------------------------------------

# What each reading's variants compose to, beside their baseline's (mpac.train's resolved
# config): exactly these keys differ, with these values.
COMPOSED = {
    "split-unscaled": {
        "env.shared_trunk": False,
        "env.hparams.reward_scale": 1.0,
        "algo.reward_scale": 1.0,  # the learner's, from the env's
    },
    "eta1e-3": {"preferences.conserve.eta": 0.001},
    "eta1e-1": {"preferences.conserve.eta": 0.1},
    "nobonus": {"algo.entropy_coef": 0.0},
    "gail-positive": {"preferences.gail.violation": "positive"},
    "lambda-lr1e-3": {"algo.lambda_lr": 0.001},
    "bins5": {"env.torque_bins": 5},
    "bins21": {"env.torque_bins": 21},
}


def _flat(value: dict, prefix: str = "") -> dict:
    out = {}
    for key, item in value.items():
        name = f"{prefix}{key}"
        out.update(_flat(item, f"{name}.") if isinstance(item, dict) else {name: item})
    return out


def _composed(plan, variant) -> dict:
    budget = plan.budget("pendulum", "paper")
    demos = "demos.npz" if variant.needs_demos else None
    args = train_overrides(Cell("pendulum", variant, 0), "paper", budget, demos)
    cfg = compose_config([*args, "run_dir=composed"])
    return _flat(OmegaConf.to_container(cfg, resolve=True))


def test_the_sweep_runs_exactly_the_readings_variants_with_their_overrides():
    plan = load_sweeps(SWEEPS)
    sweep = plan.sweeps[STUDY]
    assert sweep.reproduce_at == "paper" and sweep.envs == ("pendulum",)
    assert sweep.seeds["paper"] == (0, 1, 2, 3, 4)
    study_runs = {
        g.variant: (r, base) for r in READINGS for base, g in r.runs if g.artefact == STUDY
    }
    assert {v.id for v in sweep.variants} == set(study_runs)  # no variant beyond the readings'
    assert len(sweep.cells("paper")) == 155
    assert set(COMPOSED) == {r.id for r, _ in study_runs.values()}
    for variant in sweep.variants:
        reading, base_id = study_runs[variant.id]
        base = plan.variant(base_id)
        assert (variant.algo, variant.preferences) == (base.algo, base.preferences), variant.id
        assert variant.overrides == base.overrides + reading.overrides, variant.id
        ours, baseline = _composed(plan, variant), _composed(plan, base)
        differs = {k: ours[k] for k in ours if ours[k] != baseline.get(k)}
        assert differs == COMPOSED[reading.id], variant.id


# -- verdicts on synthetic runs ------------------------------------------------------------------


def _copy_run(results: Path, source: Group, target: Group, seed: int) -> None:
    src = results / "paper" / "runs" / source.env / source.variant / f"seed{seed}"
    dst = results / "paper" / "runs" / target.env / target.variant / f"seed{seed}"
    shutil.copytree(src, dst)
    summary = json.loads((dst / "summary.json").read_text())
    (dst / "summary.json").write_text(json.dumps(summary | {"env": target.env}))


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
            for seed in plan.sweeps[group.artefact].seeds["paper"][:5]:
                _copy_run(results, Group("fig1b", base), group, seed)
    return results


def _study(results: Path, readings=READINGS):
    ctx = rep.load_context(results, SWEEPS, PUBLISHED)
    return rep.study(ctx, readings=readings), ctx


def _edit(results: Path, variant: str, change, seeds=range(10)) -> None:
    for seed in seeds:
        run = results / "paper" / "runs" / "pendulum" / variant / f"seed{seed}"
        if run.exists():
            m = pd.read_csv(run / "metrics.csv")
            change(m)
            m.to_csv(run / "metrics.csv", index=False)


def _row(found, number: int):
    (row,) = [r for r in found.rows if r.claim == number]
    return row


def _cell(row, reading: str):
    (cell,) = [c for c in row.cells if c.reading == reading]
    return cell


def test_readings_that_change_nothing_leave_every_claim_robust(cache, tmp_path):
    """...but claim 2, which the readings of M-PAC's updates leave out on the argument that
    claim 6's GAIL part fails: here it holds, so those readings leave claim 2 untested."""
    found, ctx = _study(cache)
    assert [r.claim for r in found.rows] == [1, 2, 3, 6] and found.seeds == (0, 1, 2, 3, 4)
    for row in found.rows:
        assert row.baseline.verdict == row.on_seeds.verdict == SUPPORTED, row.claim
        assert row.seeds_suffice and row.holds_under == []
        assert row.robust == (UNDECIDED if row.claim == 2 else ROBUST), row.claim
        assert row.tested_by == sum(row.claim in r.claims for r in READINGS)
        for cell in row.cells:
            run = row.claim in READING[cell.reading].claims
            assert cell.verdict == (SUPPORTED if run else NOT_RUN), (row.claim, cell.reading)
            assert cell.flips is (False if run else None)
    # the seeds 0-4 of the baseline and of a reading are the same runs: the same numbers
    on, under = _row(found, 3).on_seeds, _cell(_row(found, 3), "nobonus").result
    assert on.parts[0].values["comparison"].paired.diff == (
        under.parts[0].values["comparison"].paired.diff
    )
    # the files: the section, a csv line per claim and column, and every number in the json
    paths = rob.write(found, tmp_path / "robustness")
    assert [p.suffix for p in paths] == [".md", ".csv", ".json", ".png"]
    assert paths[3].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text, table = paths[0].read_text(), paths[1].read_text()
    assert "| 3 | supported | supported | yes | **robust** | 9 of 9 readings | — |" in text
    assert "**undecided** (left out by (b) conserve eta 0.001" in text
    assert table.count("\n") == 1 + 4 * (2 + len(READINGS))
    data = json.loads(paths[2].read_text())
    assert [r["robust"] for r in data["rows"]] == [ROBUST, UNDECIDED, ROBUST, ROBUST]
    assert data["rows"][2]["cells"][0]["result"]["parts"][0]["holds"] is True
    report = rep.report_text(ctx, rep.compute_all(ctx), found=found)
    assert "## Robustness" in report
    # the verdict table says it too, per claim; claims 4 and 5 (ALE) are not in the study
    verdicts = report.split("## Verdicts")[1].split("\n## ")[0]
    assert "| robust: supported under all 9 readings that test it (Robustness, below) |" in (
        verdicts
    )
    assert verdicts.count("| not in the robustness study |") == 2


def test_a_reading_that_flips_a_verdict_makes_the_claim_not_robust(cache, tmp_path):
    """Without the entropy bonus, an entropy lambda that moves: claim 3 fails under that
    reading only."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def nudge(m: pd.DataFrame) -> None:
        m.loc[m["epoch"] == 3, "lambda/entropy"] = 1e-4

    _edit(results, "mpac-entropy-nobonus", nudge)
    found, _ = _study(results, (READING["nobonus"], READING["eta1e-3"]))
    row = _row(found, 3)
    flipped, kept = _cell(row, "nobonus"), _cell(row, "eta1e-3")
    assert flipped.verdict == NOT_SUPPORTED and flipped.flips
    assert [row.parts[i] for i in flipped.deciding] == ["the entropy lambda stays 0 in every run"]
    assert flipped.result.parts[3].values["largest"] == pytest.approx(1e-4)
    assert kept.verdict == SUPPORTED and kept.flips is False
    assert row.robust == NOT_ROBUST and row.holds_under == []
    assert _row(found, 6).robust == ROBUST  # Fig. 2's runs, untouched under this reading
    section = "\n".join(render.robustness_section(found))
    assert "**not supported**: P4 largest 0.0001 — **flips**" in section


def test_a_failed_claim_names_the_reading_under_which_it_holds(cache, tmp_path):
    """lambda_GAIL below lambda_reference in the baseline and every reading but GAIL's
    positive violation: claims 2 and 6 fail, and hold under that reading only."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def swap(m: pd.DataFrame) -> None:
        m["lambda/gail"], m["lambda/reference"] = m["lambda/reference"], m["lambda/gail"]

    for variant in ("mpac-all", "mpac-all-split-unscaled"):
        _edit(results, variant, swap)
    found, _ = _study(results, (READING["split-unscaled"], READING["gail-positive"]))
    for number in (2, 6):
        row = _row(found, number)
        assert row.baseline.verdict == NOT_SUPPORTED and row.on_seeds.verdict == NOT_SUPPORTED
        assert _cell(row, "gail-positive").verdict == SUPPORTED
        assert _cell(row, "gail-positive").flips
        assert _cell(row, "split-unscaled").flips is False
        assert row.holds_under == ["gail-positive"] and row.robust == NOT_ROBUST
        # what made it hold: the parts that fail in the baseline (lambda_GAIL ends above, ...)
        made = [row.on_seeds.parts[i] for i in _cell(row, "gail-positive").deciding]
        assert "EndsAbove" in {p.kind for p in made} and not any(p.holds for p in made)
    section = "\n".join(render.robustness_section(found))
    assert (
        "| 2 | not supported | not supported | yes | **not robust** | 2 of 2 readings | (d) GAIL"
        in section
    )
    assert render.robustness_verdicts(found)[2] == (
        "not robust: supported under (d) GAIL violation positive (Robustness, below)"
    )


def test_a_reading_that_leaves_claim_2_out_says_whether_that_still_stands(cache, tmp_path):
    """Readings (b), (c), (e) leave claim 2 out because claim 6's lambda_GAIL-above part decides
    it; where that part holds under the reading, claim 2 is undecided there, and the text says."""
    found, _ = _study(cache, (READING["eta1e-3"],))
    (shown,) = found.readings
    assert shown["scope_holds"] is True  # synthetic: lambda_GAIL ends above, as the paper says
    section = "\n".join(render.robustness_section(found))
    assert "that part holds, so claim 2 is *undecided* here" in section
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def swap(m: pd.DataFrame) -> None:
        m["lambda/gail"], m["lambda/reference"] = m["lambda/reference"], m["lambda/gail"]

    _edit(results, "mpac-all-eta1e-3", swap)
    found, _ = _study(results, (READING["eta1e-3"],))
    assert found.readings[0]["scope_holds"] is False
    section = "\n".join(render.robustness_section(found))
    assert "that part fails too, so claim 2 cannot hold" in section
    assert (
        "scope_holds"
        not in rep.study(
            rep.load_context(cache, SWEEPS, PUBLISHED), readings=(READING["gail-positive"],)
        ).readings[0]
    )


def test_missing_runs_leave_their_cells_pending_and_five_seeds_can_fall_short(cache, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    shutil.rmtree(results / "paper" / "runs" / "pendulum" / "mpac-conserve-bins21")

    def nudge(m: pd.DataFrame) -> None:  # seeds 5-9 only: the baseline's 0-9 fails, 0-4 holds
        m.loc[m["epoch"] == 3, "lambda/entropy"] = 1e-4

    _edit(results, "mpac-entropy", nudge, seeds=range(5, 10))
    found, _ = _study(results, (READING["bins21"], READING["bins5"]))
    row = _row(found, 3)
    waiting = _cell(row, "bins21")
    assert waiting.verdict == PENDING and waiting.flips is None
    assert {"env": "pendulum", "variant": "mpac-conserve-bins21", "n": 0, "seeds": 5} in (
        waiting.result.pending
    )
    assert row.baseline.verdict == NOT_SUPPORTED and row.on_seeds.verdict == SUPPORTED
    # seeds 0-4 do not reproduce the baseline: the study cannot say whether the claim is robust,
    # nor name a reading that makes it hold (bins5 agrees with the 5-seed baseline: supported)
    assert row.seeds_suffice is False and row.robust == UNDECIDED and row.holds_under == []
    assert _cell(row, "bins5").verdict == SUPPORTED and _cell(row, "bins5").flips is False
    section = "\n".join(render.robustness_section(found))
    assert "*pending* (mpac-conserve-bins21 0 of 5 seeds)" in section
    assert (
        "| 3 | not supported | supported | no | **undecided** (seeds 0-4 do not reproduce the "
        "baseline part by part) | 1 of 2 readings | cannot say |"
    ) in section


def test_every_part_type_has_the_number_that_decides_it():
    """A robustness cell prints each deciding part's number: every part type needs one."""
    assert {rule.__name__ for rule in rep.RULES} <= set(render.KEY)


def test_a_flip_is_a_change_of_support_and_five_seeds_must_agree_part_by_part():
    from mpac.report.claims import NOT_TESTABLE, UNTESTABLE, ClaimResult, PartResult

    assert rep.flipped(SUPPORTED, NOT_SUPPORTED) and rep.flipped(NOT_SUPPORTED, SUPPORTED)
    assert rep.flipped(NOT_SUPPORTED, NOT_SUPPORTED) is False
    # untestable or not testable tests nothing: no flip either way, and not counted as a test
    for untested in (UNTESTABLE, NOT_TESTABLE, PENDING, NOT_RUN):
        assert rep.flipped(untested, NOT_SUPPORTED) is None, untested
        assert rep.flipped(SUPPORTED, untested) is None, untested

    def result(verdict: str, *holds: bool) -> ClaimResult:
        parts = [PartResult("Expect", f"p{i}", h, {}) for i, h in enumerate(holds)]
        return ClaimResult(3, "s", (), verdict, {}, parts)

    every = result(NOT_SUPPORTED, True, False, False)
    assert rep.seeds_suffice(every, result(NOT_SUPPORTED, True, False, False)) is True
    # the same verdict on five seeds, but another part fails: they do not reproduce it
    assert rep.seeds_suffice(every, result(NOT_SUPPORTED, False, True, False)) is False
    assert rep.seeds_suffice(every, result(PENDING)) is None


def test_a_reading_whose_a2c_did_not_learn_is_untestable_against_it(cache, tmp_path):
    """Split networks with the reward unscaled: if that A2C learns nothing, "faster than A2C"
    tests nothing, so the claims read against it are not testable under the reading."""
    from mpac.report.claims import UNTESTABLE

    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def flat(m: pd.DataFrame) -> None:
        m["eval_return_mean"] = m["eval_return_mean"].iloc[0] - m["epoch"] * 0.01

    _edit(results, "a2c-split-unscaled", flat)
    for summary in (results / "paper" / "runs" / "pendulum" / "a2c-split-unscaled").glob(
        "*/summary.json"
    ):
        final = pd.read_csv(summary.parent / "metrics.csv")["eval_return_mean"].iloc[-1]
        summary.write_text(json.dumps(json.loads(summary.read_text()) | {"final_score": final}))
    found, _ = _study(results, (READING["split-unscaled"], READING["eta1e-3"]))
    # the parts compared against that A2C: claim 1's reward, claims 2's and 3's "faster than"
    against_a2c = {1: [2], 2: [0, 1, 2], 3: [0, 1, 2]}
    for number, parts in against_a2c.items():
        cell = _cell(_row(found, number), "split-unscaled")
        assert cell.verdict == UNTESTABLE and cell.flips is None, number
        assert cell.unlearned[0]["group"] == "A2C, split networks, reward x1"
        assert cell.unlearned[0]["gain"].high <= 0
        assert cell.deciding == parts, number
        for i, part in enumerate(cell.result.parts):  # the others are judged as usual: they hold
            assert part.untestable == (i in parts) and part.holds == (i not in parts), number
    # claim 6 reads no A2C: it is judged as usual; eta's reading reuses the baseline's A2C
    assert _cell(_row(found, 6), "split-unscaled").verdict == SUPPORTED
    assert _cell(_row(found, 3), "eta1e-3").verdict == SUPPORTED
    assert _row(found, 3).tested_by == 1
    section = "\n".join(render.robustness_section(found))
    idle = "A2C, split networks, reward x1 did not learn (final - step 0: "
    assert f"**untestable under this reading**: P3 {idle}" in section  # claim 1's cell
    assert f"untestable under this reading: {idle}" in section  # its parts table
    # a claim no reading tested is not robust but untested
    found, _ = _study(results, (READING["split-unscaled"],))
    assert [(r.claim, r.robust, r.tested_by) for r in found.rows[:3]] == [
        (1, UNTESTED, 0),
        (2, UNTESTED, 0),
        (3, UNTESTED, 0),
    ]
    from mpac.report.figures import study_figure

    labels = [t.get_text() for t in study_figure(found).axes[0].get_xticklabels()]
    assert labels[:3] == ["claim 1\nuntested", "claim 2\nuntested", "claim 3\nuntested"]

    # a failure that does not rest on A2C stands: an entropy lambda that moves fails claim 3
    def nudge(m: pd.DataFrame) -> None:
        m.loc[m["epoch"] == 3, "lambda/entropy"] = 1e-4

    _edit(results, "mpac-entropy-split-unscaled", nudge)
    found, _ = _study(results, (READING["split-unscaled"],))
    cell = _cell(_row(found, 3), "split-unscaled")
    assert cell.verdict == NOT_SUPPORTED and cell.flips and cell.deciding == [3]
    assert [p.untestable for p in cell.result.parts] == [True, True, True, False]
    assert _row(found, 3).robust == NOT_ROBUST


def test_a_flip_against_five_seeds_that_do_not_reproduce_the_baseline_decides_nothing(
    cache, tmp_path
):
    """The baseline holds on seeds 0-4 and fails on 0-9; a reading that fails on 0-4 flips
    against the 0-4 baseline, but the study cannot say the claim is not robust."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def nudge(m: pd.DataFrame) -> None:
        m.loc[m["epoch"] == 3, "lambda/entropy"] = 1e-4

    _edit(results, "mpac-entropy", nudge, seeds=range(5, 10))
    _edit(results, "mpac-entropy-bins5", nudge)
    found, _ = _study(results, (READING["bins5"],))
    row = _row(found, 3)
    assert row.baseline.verdict == NOT_SUPPORTED and row.on_seeds.verdict == SUPPORTED
    assert _cell(row, "bins5").flips  # against the five seeds
    assert row.seeds_suffice is False and row.robust == UNDECIDED and row.holds_under == []


def test_claim_2_left_out_on_an_argument_its_runs_undo_is_said_whatever_its_verdict(
    cache, tmp_path
):
    """(b) leaves claim 2 out because claim 6's GAIL part fails; here it holds. With (d)
    flipping claim 2 the row is not robust, and still says that (b) left it out."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def swap(m: pd.DataFrame) -> None:
        m["lambda/gail"], m["lambda/reference"] = m["lambda/reference"], m["lambda/gail"]

    _edit(results, "mpac-all-gail-positive", swap)
    found, _ = _study(results, (READING["eta1e-3"], READING["gail-positive"]))
    row = _row(found, 2)
    assert _cell(row, "gail-positive").flips and row.robust == NOT_ROBUST
    assert row.why.startswith("left out by (b) conserve eta 0.001")
    section = "\n".join(render.robustness_section(found))
    assert "**not robust** (left out by (b) conserve eta 0.001" in section


def test_the_study_refuses_seeds_it_has_no_runs_of(cache, tmp_path):
    from mpac.plan.sweeps import SweepError
    from mpac.report.__main__ import main

    ctx = rep.load_context(cache, SWEEPS, PUBLISHED)
    with pytest.raises(SweepError, match="runs seeds 0-4"):
        rep.study(ctx, seeds=tuple(range(10)))
    assert rep.study(ctx, seeds=(0, 1, 2)).seeds == (0, 1, 2)  # fewer: every cell pending
    out = tmp_path / "tables" / "robustness"
    argv = ["robustness", "--scale", "paper", "--seeds", "0-9", "--results", str(cache)]
    assert main([*argv, "--sweeps", str(SWEEPS), "--out", str(out)]) == 2
    assert not out.parent.exists()


def test_the_largest_multipliers_at_the_papers_lambda_rate_leave_out_reading_e(cache, tmp_path):
    """The report's "the multipliers stay small at the paper's lambda learning rate" reads every
    Pendulum run but those of the reading that multiplies that rate by ten."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)

    def large(m: pd.DataFrame) -> None:
        m["lambda/conserve"] = 5.0

    _edit(results, "mpac-conserve-lambda-lr1e-3", large)
    text = rep.largest_lambdas(rep.load_context(results, SWEEPS, PUBLISHED))
    assert "conserve" in text and "lambda lr" not in text and "conserve 5" not in text
    _edit(results, "mpac-conserve-eta1e-3", large)  # another reading's: read
    text = rep.largest_lambdas(rep.load_context(results, SWEEPS, PUBLISHED))
    assert "conserve 5 (M-PAC (conserve), eta 0.001, seed 0)" in text
