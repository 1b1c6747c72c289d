"""The reproduction report: rliable's metrics, verdicts that follow from synthetic runs, and the
report as a reader gets it (first screen, quotes, intervals, figures and captions).

The runs are written for every cell of the real sweeps at their ``reproduce_at`` scale, with
curves chosen so that each answer is known: on Pendulum every M-PAC variant learns faster than
A2C (seed for seed: one seed's noise is shared by its variants, as its env seeds are), removing
reference slows early learning, multipliers follow projected gradient ascent, constraints are
violated only in the first 5% of training; on ALE nothing learns.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from rliable import metrics
from scipy import stats as scipy_stats

from mpac.plan.sweeps import load_sweeps
from mpac.report import verdicts as v
from mpac.report.claims import (
    CLAIMS,
    CONTRADICTED,
    INCONCLUSIVE,
    NOT_TESTED,
    PENDING,
    REPRODUCED,
    SCALE,
)  # fmt: skip
from mpac.report.report import make_report
from mpac.report.stats import (
    _poi,
    iqm,
    iqm_ci,
    poi_ci,
    probability_of_improvement,
)  # fmt: skip

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps"
PUBLISHED = ROOT / "paper" / "published_table1.csv"
REPORT = ROOT / "paper" / "REPRODUCTION.md"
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
    for value in values[1:]:
        lam = max(0.0, lam + lr * (value - threshold))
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


def computed(results: Path) -> dict[int, object]:
    return {c.number: c for c in v.compute_all(v.load_context(results, SWEEPS, PUBLISHED))}


def rows(claim, kind: str | None = None) -> list[dict]:
    return [r for p in claim.parts for c in p["checks"] if kind in (None, c["kind"])
            for r in c["rows"]]  # fmt: skip


def test_verdicts_follow_the_runs(cache):
    found = computed(cache)
    assert found[2].verdict == REPRODUCED and found[2].confidence == "high"
    assert all(r["state"] == REPRODUCED for r in rows(found[2]))
    assert found[4].verdict == NOT_TESTED and found[4].gate == 0  # nothing learned on ALE
    assert found[5].verdict == NOT_TESTED and found[5].gate == 0  # not at the paper's budget
    assert found[5].facts["published"]["higher"] == 3  # the paper's own Table 1
    for claim in found.values():
        assert claim.verdict in SCALE
        assert all(p["state"] in SCALE for p in claim.parts)


def test_a_transient_violation_is_reported_beside_not_in_the_verdict(cache):
    """Constraints violated in the first 5% of training settle and are met at the end: the
    claim-1 rows hold, with the share of all epochs within shown beside."""
    respected = rows(computed(cache)[1], "Respected")
    assert respected and all(r["state"] == REPRODUCED for r in respected)
    assert min(r["within_share"] for r in respected) < 1  # the transient is there, and shown


def _rewrite(results: Path, variant: str, column: str, values) -> None:
    for seed_dir in (results / "paper" / "runs" / "pendulum" / variant).iterdir():
        m = pd.read_csv(seed_dir / "metrics.csv")
        m[column] = values(m)
        m.to_csv(seed_dir / "metrics.csv", index=False)


def test_a_constraint_violated_at_the_end_contradicts_claim_1(cache, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    threshold = THRESHOLD["gail"]
    _rewrite(results, "mpac-all", "violation/gail", lambda m: np.full(len(m), 2 * threshold))
    claim = computed(results)[1]
    (gail,) = [r for r in rows(claim, "Respected") if r["label"].endswith("gail")]
    assert gail["state"] == CONTRADICTED and gail["met"] == 0
    assert claim.verdict != REPRODUCED


def test_arms_equal_seed_for_seed_are_inconclusive_not_failed(cache, tmp_path):
    """Make M-PAC (entropy) learn exactly like A2C: its row says the preference never acted."""
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    a2c = results / "paper" / "runs" / "pendulum" / "a2c"
    for seed_dir in (results / "paper" / "runs" / "pendulum" / "mpac-entropy").iterdir():
        m = pd.read_csv(seed_dir / "metrics.csv")
        m["eval_return_mean"] = pd.read_csv(a2c / seed_dir.name / "metrics.csv")["eval_return_mean"]
        m.to_csv(seed_dir / "metrics.csv", index=False)
    found = rows(computed(results)[3])
    (entropy,) = [r for r in found if r["label"].startswith("M-PAC (entropy) ")]
    assert entropy["state"] == INCONCLUSIVE and "identical" in entropy["reason"]


def test_too_few_seeds_leave_a_claim_pending_and_say_which(cache, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    for seed in range(4, 10):
        shutil.rmtree(results / "paper" / "runs" / "pendulum" / "mpac-all-no-gail" / f"seed{seed}")
    claim = computed(results)[2]
    assert claim.verdict == PENDING
    assert {"env": "pendulum", "variant": "mpac-all-no-gail", "n": 4, "seeds": 10} in claim.pending


def test_a_damaged_run_is_left_out_and_named(cache, tmp_path, capsys):
    results = tmp_path / "results"
    shutil.copytree(cache, results)
    run = results / "paper" / "runs" / "pendulum" / "a2c" / "seed3"
    summary = json.loads((run / "summary.json").read_text())
    summary["files"] = {"metrics.csv": "0" * 64}  # a digest the file no longer has
    (run / "summary.json").write_text(json.dumps(summary))
    ctx = v.load_context(results, SWEEPS, PUBLISHED)
    a2c = ctx.runsets["fig1b"][("pendulum", "a2c")]
    assert 3 not in a2c.runs and "damaged files" in a2c.stale[3]
    assert "seed3" in capsys.readouterr().err


def test_report_is_written_whole_and_rebuilds_byte_for_byte(cache, tmp_path):
    out = tmp_path / "paper" / "REPRODUCTION.md"
    shutil.copytree(ROOT / "paper", tmp_path / "paper", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("reproduction", "REPRODUCTION.md"))  # fmt: skip
    first = make_report(out, cache, SWEEPS, PUBLISHED)
    text = out.read_text()
    figures = {p.name: p.read_bytes() for p in first if p.suffix == ".png"}
    make_report(out, cache, SWEEPS, PUBLISHED)
    assert out.read_text() == text
    assert all((out.parent / "reproduction" / n).read_bytes() == b for n, b in figures.items())
    claims = json.loads((out.parent / "reproduction" / "claims.json").read_text())
    assert [c["number"] for c in claims] == [c.number for c in CLAIMS]
    for name in figures:  # every figure is in the report, with its caption under it
        assert re.search(rf"!\[[^]]*\]\(reproduction/{re.escape(name)}\)\n\n\*[^*]", text), name


# -- the committed report, as a reader gets it ---------------------------------------------------


def test_the_first_screen_holds_the_summary_and_every_claims_row():
    first = REPORT.read_text().splitlines()[:60]
    claims = json.loads((ROOT / "paper" / "reproduction" / "claims.json").read_text())
    header = [i for i, line in enumerate(first) if line.startswith("| # | claim | what we tested")]
    assert header, "no summary table in the first 60 lines"
    table = first[header[0] + 2 : header[0] + 2 + len(claims)]
    for claim, line in zip(claims, table, strict=True):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[0] == str(claim["number"]) and claim["verdict"] in cells[-1]
        assert cells[4].endswith("%") and cells[5] == str(claim["seeds"])  # budget, seeds
    assert any("reproduction/summary.png" in line for line in first)
    assert len(first[header[0] - 2]) > 200  # the summary paragraph stands above the table


def normal(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def test_every_quote_is_the_papers_at_the_place_it_names():
    """paper/sentences.json is made from the paper's LaTeX (paper/paper_sentences.py)."""
    sentences = json.loads((ROOT / "paper" / "sentences.json").read_text())
    by_place: dict[str, str] = {}
    for s in sentences:
        by_place[s["where"]] = by_place.get(s["where"], "") + " " + s["sentence"]
    quoted = [p for c in CLAIMS for p in c.parts if not p.ours]
    assert len(quoted) >= 10
    for part in quoted:
        assert part.where in by_place, part.where
        assert normal(part.quote) in normal(by_place[part.where]), part.quote
    for part in (p for c in CLAIMS for p in c.parts if p.ours):
        assert not part.quote and part.test  # ours: what we read, never a quote


def test_a_paraphrase_is_not_taken_for_a_quote():
    paper = json.loads((ROOT / "paper" / "sentences.json").read_text())
    sentences = " ".join(s["sentence"] for s in paper)
    assert normal("the entropy lambda stays 0") not in normal(sentences)


INTERVAL = re.compile(r"-?\d[\d.e+-]* \[-?\d[\d.e+-]*, -?\d[\d.e+-]*\]")


def test_no_interval_is_printed_more_than_twice():
    found = INTERVAL.findall(REPORT.read_text())
    assert len(found) > 100
    counts = pd.Series(found).value_counts()
    assert counts.max() <= 2, counts[counts > 2].to_dict()


MAKING = re.compile(
    r"issue \d+|[(]issue|\bbrief\b|PAPER[_]NOTES|/tmp/|/work/|digest [0-9a-f]{6}|-dirty"
    r'|"rules": "[0-9a-f]{8}'  # a rules digest
)


@pytest.mark.parametrize("folder", ["paper", "mpac/report"])
def test_the_report_and_its_code_speak_of_the_project_only(folder):
    suffixes = (".md", ".py", ".j2", ".rst", ".json")
    files = [p for p in (ROOT / folder).rglob("*") if p.suffix in suffixes]
    bad = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in files
           for m in MAKING.finditer(p.read_text())]  # fmt: skip
    assert not bad, bad[:10]


def test_the_project_speaks_of_itself_only():
    """No file the repository ships names the tickets, the notes or the work sessions it was
    built from."""
    history = re.compile(
        r"\bissues? \d+|[(]issue|PAPER[_]NOTES|\bstop \d+|\bthis (round|session)\b", re.IGNORECASE)
    shipped = [ROOT / "README.md", ROOT / "Snakefile"]
    for folder in ("mpac", "docs", "paper", "sweeps", "bench", "workflow", "profiles", "cluster"):
        shipped += [p for p in (ROOT / folder).rglob("*") if p.is_file() and p.suffix in
                    (".md", ".py", ".j2", ".rst", ".yaml", ".smk", ".json")]  # fmt: skip
    bad = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in shipped
           for m in history.finditer(p.read_text())]  # fmt: skip
    assert not bad, bad[:10]


@pytest.mark.xfail(strict=True, reason="mpac/report/ is at about 3,200 lines, not yet 2,500")
def test_the_report_package_is_a_third_of_its_former_size():
    lines = sum(len(p.read_text().splitlines()) for p in (ROOT / "mpac" / "report").glob("*.py"))
    assert lines <= 2500, lines
