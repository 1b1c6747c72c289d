"""Table 1's runs aggregated over its seven ALE games, as rliable draws them (Agarwal et al. 2021):
interval estimates of the median, IQM, mean and optimality gap (``P.png``/``.pdf``) and the
performance profile (``P-profile.png``/``.pdf``) of human-normalised final scores (random and human
scores: ``paper/atari_random_human.csv``), with stratified bootstrap 95% CIs over the seeds each
variant has on every game (the others are left out and listed).

The workflow imports this module for :data:`ARTEFACT` and :data:`SWEEP` on every parse, so the
runs, statistics and figure libraries (torch among them: seconds a call) are imported where used.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from mpac.plan.sweeps import SweepError

if TYPE_CHECKING:
    from mpac.report.runs import RunSet

ARTEFACT = "ale_aggregate"
SWEEP = "table1"  # its runs: the seven games, A2C and M-PAC
RANDOM_HUMAN = "paper/atari_random_human.csv"
METRICS = ("Median", "IQM", "Mean", "Optimality Gap")
REPS = 5000  # bootstrap replications (rliable's own examples use 2000 to 50000)


def load_random_human(path: str | Path = RANDOM_HUMAN) -> pd.DataFrame:
    """``random`` and ``human`` scores by env name (``ms_pacman``, ...)."""
    return pd.read_csv(path).set_index("env")


@dataclass
class Aggregate:
    envs: list[str]
    labels: dict[str, str]  # variant id -> label
    scores: dict[str, np.ndarray]  # variant id -> normalised final scores, runs x games
    seeds: dict[str, list[int]]  # variant id -> the seeds used (rows of scores)
    notes: list[str]  # runs left out, and why


def normalised_matrix(
    runsets: dict[tuple[str, str], RunSet], envs: list[str], table: pd.DataFrame
) -> Aggregate:
    """Each variant's final scores over the seeds it has on every game, human-normalised per
    game: ``(score - random) / (human - random)``."""
    from mpac.report.runs import left_out_notes, seeds_text

    random, human = (table.loc[envs, k].to_numpy(dtype=np.float64) for k in ("random", "human"))
    notes = left_out_notes(list(runsets.values()))
    labels, scores, used = {}, {}, {}
    for vid in dict.fromkeys(v for _, v in runsets):
        groups = [runsets[(env, vid)] for env in envs]
        labels[vid] = groups[0].variant.label
        common = sorted(set.intersection(*(set(rs.runs) for rs in groups)))
        partial = sorted(set.union(*(set(rs.runs) for rs in groups)) - set(common))
        if partial:
            which = "seed" if len(partial) == 1 else "seeds"
            notes.append(f"{vid}: {which} {seeds_text(partial)} left out (not finished on all "
                         f"{len(envs)} games)")  # fmt: skip
        raw = np.array([[rs.runs[s].final_score for rs in groups] for s in common])
        scores[vid] = (raw.reshape(len(common), len(envs)) - random) / (human - random)
        used[vid] = common
    return Aggregate(envs, labels, scores, used, notes)


def aggregate_func(x: np.ndarray) -> np.ndarray:
    """rliable's aggregates of a runs x games matrix, in :data:`METRICS` order."""
    from rliable import metrics

    return np.array([metrics.aggregate_median(x), metrics.aggregate_iqm(x),
                     metrics.aggregate_mean(x), metrics.aggregate_optimality_gap(x)])  # fmt: skip


def _with_intervals(scores: dict[str, np.ndarray], statistic: Callable[[np.ndarray], np.ndarray],
                    reps: int, seed: int) -> tuple[dict[str, np.ndarray], ...]:  # fmt: skip
    """``statistic`` of each runs x games matrix, and its 95% interval over ``reps`` stratified
    resamples (the percentiles 2.5 and 97.5)."""
    from mpac.report.stats import CONFIDENCE, stratified_resample

    bounds = [50 * (1 - CONFIDENCE), 50 * (1 + CONFIDENCE)]
    points, intervals = {}, {}
    for name, x in scores.items():
        samples = stratified_resample(x, np.random.default_rng(seed), reps)
        points[name] = statistic(x)
        intervals[name] = np.percentile([statistic(s) for s in samples], bounds, axis=0)
    return points, intervals


def interval_estimates(scores: dict[str, np.ndarray], reps: int = REPS,
                       seed: int = 0) -> tuple[dict[str, np.ndarray], ...]:  # fmt: skip
    """Point estimates of :data:`METRICS` and their stratified bootstrap 95% CIs, shaped as
    ``rliable.library.get_interval_estimates`` returns them."""
    return _with_intervals(scores, aggregate_func, reps, seed)


def performance_profiles(scores: dict[str, np.ndarray], taus: np.ndarray, reps: int = 2000,
                         seed: int = 0) -> tuple[dict[str, np.ndarray], ...]:  # fmt: skip
    """The fraction of runs (over all games) scoring above each tau, with stratified bootstrap
    95% CIs: ``rliable.library.create_performance_profile``'s score distributions."""
    return _with_intervals(scores, lambda x: (x[..., None] > taus).mean(axis=(0, 1)), reps, seed)


def ale_aggregate_figures(agg: Aggregate, scale: str, budget: str, out: str | Path) -> list[Path]:
    """``out.png/.pdf`` (interval estimates) and ``out-profile.png/.pdf`` (performance profile)."""
    import matplotlib.pyplot as plt
    from rliable import plot_utils

    from mpac.report.figures import footer, write_figure

    scores = {agg.labels[v]: s for v, s in agg.scores.items() if len(s)}
    if not scores:
        raise SweepError(f"{ARTEFACT}: no variant has a finished run on all {len(agg.envs)} games")
    colors = dict(zip(scores, ["black", plt.get_cmap("tab10").colors[0]], strict=False))
    n_runs = ", ".join(f"{agg.labels[v]} {len(s)}" for v, s in agg.seeds.items())
    caption = [f"scale '{scale}': {budget}; {len(agg.envs)} games; runs (seeds on every game): "
               f"{n_runs}; human-normalised final scores ({RANDOM_HUMAN}); stratified "
               "bootstrap 95% CIs (rliable)"]  # fmt: skip
    if agg.notes:
        more = "; ..." if len(agg.notes) > 4 else ""
        caption.append("left out: " + "; ".join(agg.notes[:4]) + more)

    points, intervals = interval_estimates(scores)
    fig, _ = plot_utils.plot_interval_estimates(
        points, intervals, metric_names=list(METRICS), algorithms=list(scores),
        colors=colors, xlabel="Human Normalized Score", xlabel_y_coordinate=0.2,
        subfigure_width=3.4, row_height=1.5, max_ticks=3,
    )  # fmt: skip
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.42, top=0.8, wspace=0.2)
    fig.suptitle("Table 1's seven games, aggregated: A2C vs M-PAC", fontsize="xx-large")
    footer(fig, caption, 0.01)
    paths = write_figure(fig, out)

    pooled = np.concatenate([s.ravel() for s in scores.values()])
    taus = np.linspace(min(0.0, pooled.min()), max(pooled.max(), 0.05) * 1.05, 101)
    profiles, profile_cis = performance_profiles(scores, taus)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    plot_utils.plot_performance_profiles(
        profiles, taus, performance_profile_cis=profile_cis, colors=colors, ax=ax,
        xlabel=r"Human Normalized Score $(\tau)$",
    )  # fmt: skip
    ax.legend([plt.Line2D([], [], color=c) for c in colors.values()], list(colors), loc="best")
    ax.set_title("Performance profile over runs and games", fontsize="large")
    fig.subplots_adjust(left=0.14, right=0.97, bottom=0.3, top=0.92)
    footer(fig, caption, 0.01)
    return paths + write_figure(fig, Path(out).with_name(Path(out).name + "-profile"))
