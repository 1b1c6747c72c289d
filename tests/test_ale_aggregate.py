"""The rliable-style ALE aggregate (mpac.report.aggregate) on synthetic Table 1 runs: the
normalised scores, IQM and median by hand, the bootstrap, left-out seeds, and the files."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats

from mpac.plan.sweeps import load_sweeps
from mpac.report.__main__ import main, make_artefact
from mpac.report.aggregate import (
    METRICS,
    RANDOM_HUMAN,
    interval_estimates,
    load_random_human,
    normalised_matrix,
    performance_profiles,
)
from mpac.report.runs import collect
from mpac.report.stats import stratified_resample
from tests.test_aggregate import PUBLISHED, ROOT, SCALE, SWEEPS, score, write_run

TABLE = load_random_human(ROOT / RANDOM_HUMAN)
SEEDS = (0, 1, 2)


def test_the_random_human_table_covers_table1_with_sources():
    plan = load_sweeps(SWEEPS)
    table = pd.read_csv(ROOT / RANDOM_HUMAN)
    assert sorted(table.env) == sorted(plan.sweeps["table1"].envs)
    assert table.source.str.len().min() > 20
    assert (table.human > table.random).all()
    assert TABLE.loc["pong", "random"] == -20.7 and TABLE.loc["pong", "human"] == 14.6


@pytest.fixture
def results(tmp_path):
    plan = load_sweeps(SWEEPS)
    results = tmp_path / "results"
    for env in plan.sweeps["table1"].envs:
        for variant in ("a2c", "mpac"):
            for seed in SEEDS:
                write_run(results, plan, env, variant, seed)
    return results


def runsets(results):
    plan = load_sweeps(SWEEPS)
    sweep = plan.sweeps["table1"]
    return {
        (env, v.id): collect(results, SCALE, env, v, SEEDS, sweep.budgets[SCALE])
        for env in sweep.envs
        for v in sweep.variants
    }, list(sweep.envs)


def by_hand(variant: str, envs: list[str]) -> np.ndarray:
    return np.array([[(score(env, variant, s) - TABLE.loc[env, "random"])
                      / (TABLE.loc[env, "human"] - TABLE.loc[env, "random"]) for env in envs]
                     for s in SEEDS])  # fmt: skip


def test_scores_are_human_normalised_runs_by_games(results):
    sets, envs = runsets(results)
    agg = normalised_matrix(sets, envs, TABLE)
    assert agg.seeds == {"a2c": list(SEEDS), "mpac": list(SEEDS)} and not agg.notes
    for variant in ("a2c", "mpac"):
        np.testing.assert_allclose(agg.scores[variant], by_hand(variant, envs))
    # pong, A2C seed 0: (100 - -20.7) / (14.6 - -20.7)
    assert agg.scores["a2c"][0, envs.index("pong")] == pytest.approx(120.7 / 35.3)


def test_point_estimates_are_median_iqm_mean_and_gap_by_hand(results):
    sets, envs = runsets(results)
    agg = normalised_matrix(sets, envs, TABLE)
    points, intervals = interval_estimates(agg.scores, reps=200)
    x = np.sort(by_hand("mpac", envs).ravel())  # 21 scores: IQM = mean of the middle half
    iqm = scipy_stats.trim_mean(x, 0.25)
    assert iqm == pytest.approx(x[5:16].mean())  # trim_mean cuts int(0.25 * 21) = 5 each end
    expected = [np.median(x), iqm, x.mean(), np.mean(np.maximum(1 - x, 0))]
    np.testing.assert_allclose(points["mpac"], expected)
    assert list(METRICS) == ["Median", "IQM", "Mean", "Optimality Gap"]
    low, high = intervals["mpac"]
    assert (low <= points["mpac"] + 1e-12).all() and (points["mpac"] <= high + 1e-12).all()


def test_bootstrap_keeps_each_games_runs_in_their_column():
    x = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]])
    samples = stratified_resample(x, np.random.default_rng(0), 50)
    assert samples.shape == (50, 3, 2)
    assert set(np.unique(samples[..., 0])) <= {0.0, 1.0, 2.0}
    assert set(np.unique(samples[..., 1])) <= {10.0, 11.0, 12.0}
    again = stratified_resample(x, np.random.default_rng(0), 50)
    np.testing.assert_array_equal(samples, again)


def test_constant_scores_have_a_point_interval_and_a_step_profile():
    scores = {"A": np.full((4, 7), 0.5)}
    points, intervals = interval_estimates(scores, reps=100)
    np.testing.assert_allclose(intervals["A"], [points["A"], points["A"]])
    taus = np.array([0.0, 0.49, 0.5, 0.9])
    profiles, cis = performance_profiles(scores, taus, reps=100)
    np.testing.assert_array_equal(profiles["A"], [1.0, 1.0, 0.0, 0.0])  # fraction > tau
    np.testing.assert_array_equal(cis["A"], [profiles["A"], profiles["A"]])


def test_a_seed_missing_on_one_game_is_left_out_everywhere(results):
    sets, envs = runsets(results)
    (results / SCALE / "runs" / "pong" / "mpac" / "seed1" / "summary.json").unlink()
    sets, envs = runsets(results)
    agg = normalised_matrix(sets, envs, TABLE)
    assert agg.seeds["mpac"] == [0, 2] and agg.seeds["a2c"] == list(SEEDS)
    assert agg.scores["mpac"].shape == (2, 7)
    assert any("mpac: seed 1 left out" in n for n in agg.notes)


def test_the_subcommand_writes_both_figures(results, tmp_path, capsys):
    out = tmp_path / "fig" / "ale"
    paths, notes = make_artefact("ale_aggregate", SCALE, out, results, SWEEPS, SEEDS, PUBLISHED)
    assert sorted(p.name for p in paths) == ["ale-profile.pdf", "ale-profile.png", "ale.pdf",
                                             "ale.png"]  # fmt: skip
    assert not notes
    image = mpimg.imread(out.with_suffix(".png"))
    assert image.shape[1] > 1000 and image.std() > 0.05  # drawn, not blank
    code = main(["ale_aggregate", "--results", str(results), "--scale", SCALE, "--seeds",
                 "0-2", "--out", str(out)])  # fmt: skip
    assert code == 0 and "ale.png" in capsys.readouterr().out


def test_no_runs_is_one_line_exit_2(tmp_path, capsys):
    code = main(["ale_aggregate", "--results", str(tmp_path), "--scale", SCALE,
                 "--out", str(tmp_path / "x")])  # fmt: skip
    assert code == 2
    assert "no variant has a finished run on all 7 games" in capsys.readouterr().err
