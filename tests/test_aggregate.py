"""Aggregators on synthetic runs: known means and bootstrap CIs, missing seeds, files written."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
import yaml

from mpac.plan.layout import run_dir
from mpac.plan.sweeps import Plan, load_sweeps
from mpac.report.__main__ import make_artefact
from mpac.report.runs import seeds_text
from mpac.report.stats import bootstrap_ci

ROOT = Path(__file__).resolve().parent.parent
SWEEPS = ROOT / "sweeps"
PUBLISHED = ROOT / "paper" / "published_table1.csv"
SCALE = "smoke"


# -- the interval ----------------------------------------------------------------------------


def test_bootstrap_of_constant_values_is_that_value():
    est = bootstrap_ci([3.5] * 7)
    assert (est.mean, est.low, est.high, est.n) == (3.5, 3.5, 3.5, 7)


def test_bootstrap_of_half_zeros_half_ones_matches_the_binomial():
    # The bootstrap mean of five 0s and five 1s is Binomial(10, 1/2) / 10: its 2.5% and 97.5%
    # quantiles are 2/10 and 8/10 (P(X<=1) = 0.011 < 0.025 < P(X<=2) = 0.055, and symmetrically).
    est = bootstrap_ci([0.0] * 5 + [1.0] * 5)
    assert est.mean == 0.5
    assert est.low == pytest.approx(0.2) and est.high == pytest.approx(0.8)


def test_bootstrap_interval_is_near_the_normal_one_and_deterministic():
    values = np.random.default_rng(1).normal(10.0, 2.0, size=40)
    est = bootstrap_ci(values)
    half = 1.96 * values.std(ddof=0) / math.sqrt(len(values))
    assert est.low == pytest.approx(values.mean() - half, abs=0.15)
    assert est.high == pytest.approx(values.mean() + half, abs=0.15)
    assert bootstrap_ci(values) == est  # the same runs give the same table


def test_bootstrap_of_one_value_has_no_interval_and_nans_are_dropped():
    one = bootstrap_ci([4.0, math.nan])
    assert one.n == 1 and one.mean == 4.0 and math.isnan(one.low) and not one.has_interval
    assert bootstrap_ci([]).n == 0


# -- synthetic runs --------------------------------------------------------------------------


ENV_OFFSET = {
    "pendulum": -1000.0,
    "acrobot": -500.0,  # Fig. 1b's Acrobot reading (sweeps/fig1b_acrobot.yaml)
    "ms_pacman": 1000.0,
    "beam_rider": 2000.0,
    "breakout": 0.0,
    "pong": 0.0,
    "seaquest": 3000.0,
    "space_invaders": 400.0,
    "qbert": 5000.0,
}


def score(env: str, variant: str, seed: int) -> float:
    """A known final score per cell: A2C 100 + seed, M-PAC 200 + 2 seed, plus an env offset."""
    offset = ENV_OFFSET[env]
    base = {"a2c": 100.0, "mpac": 200.0}.get(variant, 300.0)
    slope = {"a2c": 1.0, "mpac": 2.0}.get(variant, 3.0)
    return offset + base + slope * seed


def write_run(
    results: Path, plan: Plan, env: str, variant: str, seed: int, budget: dict | None = None
) -> Path:
    """A run folder as mpac.train leaves it, with a rising curve that ends at ``score``."""
    budget = budget or plan.budget(env, SCALE)
    prefs = list(plan.variant(variant).preferences)
    run = Path(run_dir(results, SCALE, env, variant, seed))
    run.mkdir(parents=True, exist_ok=True)
    num_envs = 8 if env == "pendulum" else 16
    epochs = budget["epochs"]
    final = score(env, variant, seed)
    rows = []
    for epoch in range(epochs + 1):
        row = {
            "env_steps": epoch * budget["steps_per_epoch"] * num_envs,
            "epoch": epoch,
            "eval_return_mean": final * epoch / epochs,
        }
        for i, k in enumerate(prefs):
            row[f"lambda/{k}"] = 0.01 * (i + 1) * epoch + 0.001 * seed
        rows.append(row)
    pd.DataFrame(rows).to_csv(run / "metrics.csv", index=False)
    summary = {
        "env": env,
        "algo": plan.variant(variant).algo,
        "preferences": prefs,
        "seed": seed,
        "scale": SCALE,
        "budget": budget,
        "final_score": final,
    }
    (run / "summary.json").write_text(json.dumps(summary))
    (run / "config.yaml").write_text(yaml.safe_dump({"env": {"name": env, "num_envs": num_envs}}))
    return run


@pytest.fixture
def plan() -> Plan:
    return load_sweeps(SWEEPS)


@pytest.fixture
def cache(tmp_path: Path, plan: Plan) -> Path:
    results = tmp_path / "results"
    for cell in plan.cells(SCALE):
        write_run(results, plan, cell.env, cell.variant.id, cell.seed)
    return results


def table(cache: Path, tmp_path: Path, **kwargs) -> tuple[pd.DataFrame, str, str]:
    out = tmp_path / "out" / "table1"
    paths, _ = make_artefact("table1", SCALE, out, cache, SWEEPS, published=PUBLISHED, **kwargs)
    assert sorted(p.suffix for p in paths) == [".csv", ".html", ".md", ".tex"]
    md, tex = out.with_suffix(".md").read_text(), out.with_suffix(".tex").read_text()
    as_text = {f"ours_{v}_left_out": str for v in ("a2c", "mpac")}
    return pd.read_csv(out.with_suffix(".csv"), dtype=as_text, keep_default_na=False), md, tex


def test_table1_means_cis_and_seed_counts(cache, tmp_path, plan):
    rows, md, tex = table(cache, tmp_path)
    seeds = plan.sweeps["table1"].seeds[SCALE]
    assert list(rows.env) == list(plan.sweeps["table1"].envs)  # one row per game, paper's order
    for _, row in rows.iterrows():
        for variant in ("a2c", "mpac"):
            expected = [score(row.env, variant, s) for s in seeds]
            est = bootstrap_ci(expected)
            assert row[f"ours_{variant}_mean"] == pytest.approx(np.mean(expected))
            assert row[f"ours_{variant}_ci_low"] == pytest.approx(est.low, rel=1e-5)
            assert row[f"ours_{variant}_ci_high"] == pytest.approx(est.high, rel=1e-5)
            assert est.low < np.mean(expected) < est.high
            assert row[f"ours_{variant}_n"] == len(seeds)
    pong = rows.set_index("env").loc["pong"]
    assert pong.mpac_paper_ppo == 20.7 and pong.ppo_paper_a2c == 19.7 and pong.game == "Pong"
    assert (rows.scale == SCALE).all() and rows.budget.str.contains("epochs").all()


def test_table1_bolds_the_best_as_the_paper_and_prints_scale_and_budget(cache, tmp_path):
    _, md, tex = table(cache, tmp_path)
    pong = next(line for line in md.splitlines() if line.startswith("| Pong"))
    cells = [c.strip() for c in pong.strip("|").split("|")]
    # ours: M-PAC (200 + 2s) beats A2C (100 + s); the paper's row: PPO 20.7 is best
    assert cells[2].startswith("**") and not cells[1].startswith("**")
    assert cells[4] == "**20.7**" and cells[3] == "19.7" and cells[5] == "20.41"
    assert "| 1590.0 |" in md  # a published value prints as its source wrote it
    seaquest = next(line for line in md.splitlines() if line.startswith("| Seaquest"))
    assert "**1714.3**" in seaquest  # the paper's A2C wins Seaquest
    assert f"scale '{SCALE}'" in md and "epochs x" in md and "Schulman" in md
    assert "A2C [1] and A2C [2] differ on MsPacman, Qbert;" in md
    for needle in (
        "\\toprule",
        "\\midrule",
        "\\bottomrule",
        "\\textbf{20.7}",
        "booktabs",
        f"scale '{SCALE}'",
    ):
        assert needle in tex


def test_only_a_detectable_difference_is_bold(cache, tmp_path, plan):
    """M-PAC 0.01 above or below A2C's 120.0, the sign flipping between seeds: nothing is
    detectable, so neither is bold (the old rule bolded the larger printed mean)."""
    for variant, final in (("a2c", 120.0), ("mpac", 120.0)):
        for seed_dir in (cache / SCALE / "runs" / "pong" / variant).iterdir():
            seed = int(seed_dir.name.removeprefix("seed"))
            shift = 0.01 * (-1) ** seed if variant == "mpac" else 0.0
            summary = json.loads((seed_dir / "summary.json").read_text())
            summary["final_score"] = final + shift
            (seed_dir / "summary.json").write_text(json.dumps(summary))
    rows, md, _ = table(cache, tmp_path)
    pong = next(line for line in md.splitlines() if line.startswith("| Pong"))
    cells = [c.strip() for c in pong.strip("|").split("|")]
    assert not cells[1].startswith("**") and not cells[2].startswith("**")
    assert rows.set_index("env").loc["pong"].ours_relation == "no detectable difference"
    assert "only where the difference is detectable" in md and "at n = 5" in md


def test_a_missing_seed_shows_as_fewer_seeds(cache, tmp_path, plan):
    gone = cache / SCALE / "runs" / "pong" / "mpac" / "seed1"
    (gone / "summary.json").unlink()  # an unfinished run: metrics but no summary
    rows, md, _ = table(cache, tmp_path)
    pong = rows.set_index("env").loc["pong"]
    seeds = [s for s in plan.sweeps["table1"].seeds[SCALE] if s != 1]
    assert pong.ours_mpac_n == len(seeds) and pong.ours_a2c_n == len(seeds) + 1
    assert pong.ours_mpac_mean == pytest.approx(np.mean([score("pong", "mpac", s) for s in seeds]))
    assert str(pong.ours_mpac_left_out) == "1"
    assert f"(n={len(seeds)})" in md and "pong / mpac: missing seeds 1" in md
    with pytest.raises(ValueError, match="missing seeds 1"):
        table(cache, tmp_path, require_all=True)


def test_a_run_of_another_budget_is_left_out_not_averaged(cache, tmp_path, plan):
    other = dict(plan.budget("breakout", SCALE), epochs=99)
    write_run(cache, plan, "breakout", "a2c", 0, budget=other)
    rows, md, _ = table(cache, tmp_path)
    breakout = rows.set_index("env").loc["breakout"]
    assert breakout.ours_a2c_n == len(plan.sweeps["table1"].seeds[SCALE]) - 1
    assert "breakout / a2c: seed 0 left out (made with budget" in md


def test_seeds_can_be_narrowed(cache, tmp_path):
    rows, md, _ = table(cache, tmp_path, seeds=(0, 2))
    assert (rows.ours_a2c_n == 2).all() and "seeds 0,2" in md


@pytest.mark.parametrize("artefact", ["fig1a", "fig1b", "fig2", "fig3", "fig4"])
def test_figures_are_written_as_pdf_and_png(cache, tmp_path, artefact):
    out = tmp_path / "figures" / artefact
    paths, notes = make_artefact(artefact, SCALE, out, cache, SWEEPS)
    assert notes == []
    pdf, png = out.with_suffix(".pdf"), out.with_suffix(".png")
    assert set(paths) == {pdf, png}
    assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > 5_000
    image = mpimg.imread(png)
    assert image.shape[0] > 500 and image.shape[1] > 800
    assert image[..., :3].std() > 0.05  # something is drawn, not a blank canvas


def test_curve_band_is_the_bootstrap_over_seeds(cache, plan):
    from mpac.report.runs import collect

    sweep = plan.sweeps["fig2"]
    rs = collect(
        cache, SCALE, "pendulum", plan.variant("mpac-all"), sweep.seeds[SCALE], sweep.budgets[SCALE]
    )
    steps, matrix = rs.curve_matrix("lambda/conserve")
    assert matrix.shape == (len(sweep.seeds[SCALE]), sweep.budgets[SCALE]["epochs"] + 1)
    assert steps[1] == sweep.budgets[SCALE]["steps_per_epoch"] * 8
    assert np.allclose(matrix[:, -1], [0.02 * 2 + 0.001 * s for s in sweep.seeds[SCALE]])


def test_seeds_text_is_compact():
    assert seeds_text([0, 1, 2, 3, 5, 7, 8]) == "0-3,5,7-8"
    assert seeds_text(list(range(10))) == "0-9"


def test_a_seed_of_another_config_is_left_out_not_mixed(cache, tmp_path, plan):
    run = cache / SCALE / "runs" / "qbert" / "mpac" / "seed2"
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["preferences"] = {"entropy": {"threshold": 9.0}}  # same scale and budget, other config
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    rows, md, _ = table(cache, tmp_path)
    qbert = rows.set_index("env").loc["qbert"]
    assert qbert.ours_mpac_n == len(plan.sweeps["table1"].seeds[SCALE]) - 1
    assert "qbert / mpac: seed 2 left out (made with config" in md and "not the other seeds'" in md


def test_a_cut_or_edited_run_file_is_left_out_and_named(cache, plan, tmp_path):
    """A run's summary records the digests of what it wrote (mpac.runcheck): a metrics.csv cut
    short no longer matches, and no table reads it."""
    from mpac.runio import file_digests

    run = cache / SCALE / "runs" / "pong" / "a2c" / "seed1"
    summary = json.loads((run / "summary.json").read_text())
    digests = file_digests(run, ("metrics.csv", "config.yaml"))
    (run / "summary.json").write_text(json.dumps({**summary, "files": digests}))
    rows, md, _ = table(cache, tmp_path)
    n = len(plan.sweeps["table1"].seeds[SCALE])
    assert rows.set_index("env").loc["pong"].ours_a2c_n == n  # whole: read
    metrics = (run / "metrics.csv").read_bytes()
    (run / "metrics.csv").write_bytes(metrics[: len(metrics) // 2])
    rows, md, _ = table(cache, tmp_path / "cut")
    assert rows.set_index("env").loc["pong"].ours_a2c_n == n - 1
    assert "pong / a2c: seed 1 left out (made with damaged files (metrics.csv is not the file" in md


def test_a_run_made_by_other_code_is_left_out_with_what_changed(cache, plan):
    """Given what each run is expected to be, a run whose identity marker is another is left out,
    named with the cause (here: the trainer's code changed)."""
    from mpac.identity import manifest
    from mpac.report.runs import collect, left_out_notes

    sweep = plan.sweeps["table1"]
    seeds, budget = sweep.seeds[SCALE], sweep.budgets[SCALE]
    expected = manifest("run", ["env=pong", "algo=a2c", "preferences=[]"])
    made = {**expected, "code": {**expected["code"], "mpac/trainer.py": "0" * 16}}
    made["identity"] = "1" * 16
    for seed in seeds:
        marker = expected if seed != seeds[0] else made
        run = cache / SCALE / "runs" / "pong" / "a2c" / f"seed{seed}"
        (run / f"identity-{marker['identity']}.json").write_text(json.dumps(marker))
    a2c = collect(cache, SCALE, "pong", plan.variant("a2c"), seeds, budget, lambda s: expected)
    assert sorted(a2c.runs) == list(seeds[1:])
    assert a2c.stale == {seeds[0]: "other code: mpac/trainer.py changed"}
    assert left_out_notes([a2c]) == [
        f"pong / a2c: seed {seeds[0]} left out (made with other code: mpac/trainer.py changed)"
    ]


def test_the_seeds_left_out_for_one_reason_make_one_note(cache, plan):
    from mpac.report.runs import collect, left_out_notes

    sweep = plan.sweeps["table1"]
    seeds, budget = sweep.seeds[SCALE], sweep.budgets[SCALE]
    a2c = collect(cache, SCALE, "pong", plan.variant("a2c"), seeds, budget)
    a2c.stale = {0: "budget x", 1: "budget x", 2: "budget x", 5: "scale 'y'"}
    assert left_out_notes([a2c]) == [
        "pong / a2c: seeds 0-2 left out (made with budget x)",
        "pong / a2c: seed 5 left out (made with scale 'y')",
    ]


def test_a_run_of_another_learner_or_other_preferences_is_left_out_of_its_cell(
    cache, plan, tmp_path
):
    """A folder holding another variant's run (a copy gone wrong, a renamed variant) is not
    read as this one: the summary's algo and preferences must be the variant's."""
    import shutil

    from mpac.report.runs import collect

    results = tmp_path / "learner" / "results"
    shutil.copytree(cache, results)
    sweep = plan.sweeps["table1"]
    seeds, budget = sweep.seeds[SCALE], sweep.budgets[SCALE]
    folder = results / SCALE / "runs" / "pong" / "a2c"
    changes = ({"algo": "sb3_a2c"}, {"preferences": ["entropy"]})
    for seed, change in zip(seeds[:2], changes, strict=True):
        path = folder / f"seed{seed}" / "summary.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), **change}))
    a2c = collect(results, SCALE, "pong", plan.variant("a2c"), seeds, budget)
    assert a2c.n == len(seeds) - 2
    assert a2c.stale[seeds[0]] == "algo 'sb3_a2c', not the variant's 'a2c'"
    assert a2c.stale[seeds[1]] == "preferences ['entropy'], not the variant's []"
    mpac = plan.variant("mpac")  # preferences in another order are the same variant
    path = results / SCALE / "runs" / "pong" / "mpac" / f"seed{seeds[0]}" / "summary.json"
    path.write_text(
        json.dumps({**json.loads(path.read_text()), "preferences": mpac.preferences[::-1]})
    )
    assert collect(results, SCALE, "pong", mpac, seeds, budget).n == len(seeds)


def test_a_table_beside_prints_its_rows_below_each_labelled_with_its_scale(tmp_path):
    """Table 1 with ``beside``: the other table's rows follow, with a scale column, its peer's
    column (``not run`` in the rows without it) and the published values only once."""
    import shutil

    sweeps = tmp_path / "sweeps"
    shutil.copytree(SWEEPS, sweeps)
    first = sweeps / "table1.yaml"
    beside = "\nbeside: [more]\nreproduce_at:"
    first.write_text(first.read_text().replace("\nreproduce_at:", beside))
    (sweeps / "more.yaml").write_text(yaml.safe_dump({
        "artefact": "more", "title": "more", "kind": "table", "reproduce_at": SCALE,
        "envs": ["pong"], "seeds": "0-2",
        "variants": [{"id": "a2c", "algo": "a2c"}, {"id": "sb3-ppo", "algo": "sb3_ppo"},
                     {"id": "mpac", "algo": "mpac", "preferences": ["entropy", "conserve"]}]}))
    plan = load_sweeps(sweeps)
    results = tmp_path / "results"
    for cell in plan.cells(SCALE, None, ["table1", "more"]):
        write_run(results, plan, cell.env, cell.variant.id, cell.seed)
    out = tmp_path / "out" / "table1"
    make_artefact("table1", SCALE, out, results, sweeps, published=PUBLISHED, beside=True)
    rows = pd.read_csv(out.with_suffix(".csv"), keep_default_na=False)
    assert len(rows) == len(plan.sweeps["table1"].envs) + 1 and rows.iloc[-1].env == "pong"
    assert float(rows.iloc[-1]["ours_sb3-ppo_mean"]) == pytest.approx(303.0)  # 300 + 3 s
    assert rows.iloc[-1].seeds == "0-2" and rows.iloc[0].seeds == "0-2"
    lines = [line for line in out.with_suffix(".md").read_text().splitlines() if "|" in line]
    assert lines[0].startswith("| Game | Scale | A2C (ours) | M-PAC (ours) | PPO (ours) |")
    cells = [c.strip() for c in lines[-1].strip("|").split("|")]
    assert cells[:2] == ["Pong", SCALE] and cells[4].startswith("303.0") and cells[5:] == [""] * 4
    assert [c.strip() for c in lines[2].strip("|").split("|")][4] == "not run"
    assert "Below, pong at scale" in out.with_suffix(".md").read_text()
    alone, _ = make_artefact("table1", SCALE, tmp_path / "alone" / "t", results, sweeps,
                             published=PUBLISHED)  # fmt: skip
    assert "Scale" not in (tmp_path / "alone" / "t.md").read_text()  # asked at a scale: alone


def test_beside_names_a_table(tmp_path):
    import shutil

    from mpac.plan.sweeps import SweepError

    sweeps = tmp_path / "sweeps"
    shutil.copytree(SWEEPS, sweeps)
    first = sweeps / "table1.yaml"
    beside = "\nbeside: [fig4]\nreproduce_at:"
    first.write_text(first.read_text().replace("\nreproduce_at:", beside))
    with pytest.raises(SweepError, match="beside: 'fig4' must be a table sweep"):
        load_sweeps(sweeps)
    assert "table1" in load_sweeps(sweeps, keep_broken=True).broken
