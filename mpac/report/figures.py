"""The paper's figures from runs: learning curves (Figs. 1a, 1b, 3, 4) and multipliers (Fig. 2).

Every curve is the mean over seeds at each evaluation point with a shaded 95% bootstrap CI; the
legend gives each curve's number of seeds, and the footer the scale, the budget and any runs left
out, so a figure can never be mistaken for one made at another budget.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; never a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from mpac.plan.sweeps import Sweep  # noqa: E402
from mpac.report.readings import NOT_ROBUST, ROBUST, UNDECIDED, UNTESTED  # noqa: E402
from mpac.report.runs import RunSet, left_out_notes, seeds_text  # noqa: E402
from mpac.report.stats import bootstrap_curve  # noqa: E402

ENV_TITLES = {
    "pendulum": "Pendulum",
    "acrobot": "Acrobot",
    "cartpole": "CartPole",
    "ms_pacman": "Ms. Pac-Man",
    "beam_rider": "BeamRider",
    "breakout": "Breakout",
    "pong": "Pong",
    "seaquest": "Seaquest",
    "space_invaders": "Space Invaders",
    "qbert": "Qbert",
}
PREFERENCE_LABELS = {
    "entropy": "entropy",
    "conserve": "conserve",
    "reference": "BC (reference)",
    "gail": "GAIL",
}
COLORS = plt.get_cmap("tab10").colors
# one colour per variant in every figure; A2C, the baseline, is always black
VARIANT_COLORS = {
    "a2c": "black",
    "mpac": COLORS[0],
    "mpac-all": COLORS[3],
    "mpac-entropy": COLORS[2],
    "mpac-conserve": COLORS[1],
    "mpac-all-no-entropy": COLORS[2],
    "mpac-all-no-conserve": COLORS[1],
    "mpac-all-no-reference": COLORS[4],
    "mpac-all-no-gail": COLORS[5],
}


# and one line style per curve of a panel, so that curves that coincide stay visible
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 2)))


def variant_color(variant_id: str, index: int):
    return VARIANT_COLORS.get(variant_id, COLORS[(index + 6) % len(COLORS)])


def _band(
    ax, x: np.ndarray, matrix: np.ndarray, label: str, color, index: int, alpha: float = 0.15
) -> int:
    """Plot the mean and CI band of a (seeds x points) matrix; returns the number of seeds."""
    if matrix.size == 0:
        return 0
    mean, low, high, n = bootstrap_curve(matrix)
    style = LINESTYLES[index % len(LINESTYLES)]
    label = f"{label} (n={int(n.max())})"
    ax.plot(x, mean, color=color, linestyle=style, label=label, linewidth=1.6, zorder=3)
    ok = ~np.isnan(low)
    if ok.any():
        ax.fill_between(x[ok], low[ok], high[ok], color=color, alpha=alpha, linewidth=0)
    return int(n.max())


def _footer(
    fig,
    sweep: Sweep,
    scale: str,
    budget: str,
    seeds: tuple[int, ...],
    runsets: list[RunSet],
    extra: str = "",
) -> float:
    """Write the caption under the axes; returns the share of the figure's height it takes, so
    that the layout keeps the axes (and their labels) above it."""
    lines = [
        f"scale '{scale}': {budget}; seeds {seeds_text(seeds)}; "
        f"mean over seeds, shaded 95% bootstrap CI{extra}"
    ]
    notes = left_out_notes(runsets)
    if notes:
        shown = "; ".join(notes[:6]) + (f"; and {len(notes) - 6} more" if len(notes) > 6 else "")
        lines.append("left out: " + shown)
    width = int(fig.get_figwidth() * 17)  # characters of 7 pt text across the figure
    text = "\n".join(textwrap.fill(line, width) for line in lines)
    fig.text(0.01, 0.005, text, ha="left", va="bottom", fontsize=7, color="0.25")
    line_inches = 7 * 1.25 / 72  # a 7 pt line with matplotlib's default line spacing
    return 0.01 + (text.count("\n") + 1) * line_inches / fig.get_figheight()


def _steps_label(runsets: list[RunSet]) -> str:
    num_envs = next((rs.num_envs() for rs in runsets if rs.num_envs()), None)
    return f"env steps (all {num_envs} parallel envs)" if num_envs else "env steps"


def curves_figure(
    sweep: Sweep,
    runsets: dict[tuple[str, str], RunSet],
    scale: str,
    budget: str,
    seeds: tuple[int, ...],
):
    """One panel per env of the sweep, one curve per variant: evaluation return against steps."""
    envs = list(sweep.envs)
    if len(envs) == 1:
        fig, axes = plt.subplots(1, 1, figsize=(7.5, 5.0), squeeze=False)
    else:
        cols = 2
        rows = math.ceil(len(envs) / cols)  # each panel carries its own legend
        fig, axes = plt.subplots(rows, cols, figsize=(11, 3.0 * rows), squeeze=False)
    flat = list(axes.flat)
    used = []
    for ax, env in zip(flat, envs, strict=False):
        for i, variant in enumerate(sweep.variants):
            rs = runsets[(env, variant.id)]
            x, matrix = rs.curve_matrix("eval_return_mean")
            alpha = 0.15 if len(sweep.variants) <= 3 else 0.08  # many bands: keep lines legible
            _band(ax, x, matrix, variant.label, variant_color(variant.id, i), i, alpha)
            used.append(rs)
        ax.set_title(ENV_TITLES.get(env, env), fontsize=11)
        ax.set_xlabel(_steps_label([runsets[(env, v.id)] for v in sweep.variants]), fontsize=8)
        ax.set_ylabel("evaluation return", fontsize=8)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
        if not ax.lines:
            ax.text(0.5, 0.5, "no runs yet", ha="center", va="center", transform=ax.transAxes,
                    color="0.4")  # fmt: skip
        elif len(envs) > 1:
            ax.legend(fontsize=7, loc="best")
    if len(envs) == 1 and flat[0].lines:
        flat[0].legend(fontsize=9, loc="best")
    for ax in flat[len(envs) :]:
        ax.axis("off")
    fig.suptitle(sweep.title, fontsize=12)
    caption = _footer(fig, sweep, scale, budget, seeds, used)
    fig.tight_layout(rect=(0, caption, 1, 0.97))
    return fig


def lambdas_figure(
    sweep: Sweep,
    runsets: dict[tuple[str, str], RunSet],
    scale: str,
    budget: str,
    seeds: tuple[int, ...],
):
    """The multiplier of each preference against steps (one panel per env and variant)."""
    pairs = [(e, v) for e in sweep.envs for v in sweep.variants]
    fig, axes = plt.subplots(1, len(pairs), figsize=(7.5 * len(pairs), 5.0), squeeze=False)
    for ax, (env, variant) in zip(axes.flat, pairs, strict=True):
        rs = runsets[(env, variant.id)]
        for i, pref in enumerate(variant.preferences):
            x, matrix = rs.curve_matrix(f"lambda/{pref}")
            _band(ax, x, matrix, PREFERENCE_LABELS.get(pref, pref), COLORS[i % len(COLORS)], i)
        ax.set_title(f"{ENV_TITLES.get(env, env)}: {variant.label}", fontsize=11)
        ax.set_xlabel(_steps_label([rs]), fontsize=9)
        ax.set_ylabel(r"$\lambda_k$", fontsize=10)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=9, loc="best")
        else:
            ax.text(0.5, 0.5, "no runs yet", ha="center", va="center", transform=ax.transAxes,
                    color="0.4")  # fmt: skip
    fig.suptitle(sweep.title, fontsize=12)
    used = [runsets[(e, v.id)] for e, v in pairs]
    caption = _footer(fig, sweep, scale, budget, seeds, used, extra="; lambda after each epoch")
    fig.tight_layout(rect=(0, caption, 1, 0.96))
    return fig


def save_png(fig, path: Path) -> Path:
    """Write ``fig`` whole as a PNG, atomically, with no software stamp (a rebuild is byte for
    byte the same), and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=100, metadata={"Software": None})
    plt.close(fig)
    tmp.replace(path)
    return path


def write_figure(fig, prefix: str | Path) -> list[Path]:
    """``prefix.pdf`` and ``prefix.png``; returns the paths written."""
    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    paths = [prefix.with_suffix(".pdf"), prefix.with_suffix(".png")]
    for path in paths:
        tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
        fig.savefig(tmp, dpi=150)
        tmp.replace(path)
    plt.close(fig)
    return paths


# the robustness study's verdicts as colours (mpac.report.claims' verdict texts)
VERDICT_COLORS = {
    "supported": "#4daf4a",
    "not supported": "#e41a1c",
    "untestable under this reading": "#a6a6a6",
    "not testable at this scale": "#a6a6a6",
    "not run": "#f2f2f2",
}
VERDICT_SHORT = {
    "supported": "supported",
    "not supported": "not\nsupported",
    "untestable under this reading": "untestable",
    "not testable at this scale": "not\ntestable",
    "not run": "not run",
}


ROBUSTNESS_WORDS = (ROBUST, NOT_ROBUST, UNTESTED, UNDECIDED)  # else "robustness pending"


def study_figure(study) -> plt.Figure:
    """The robustness study (:class:`mpac.report.readings.Study`) as a grid: a row per reading
    (the baseline's first), a column per claim, each cell its verdict's colour; a black frame
    where the reading flips the claim. Pending cells are white."""
    rows = study.rows
    seeds = seeds_text(study.seeds)
    names = {r["id"]: r["label"] for r in study.readings}
    lines = [("baseline, every seed", [(r.baseline.verdict, False) for r in rows])]
    lines.append((f"baseline, seeds {seeds}", [(r.on_seeds.verdict, False) for r in rows]))
    for i, reading in enumerate(study.readings):
        lines.append(
            (names[reading["id"]], [(r.cells[i].verdict, bool(r.cells[i].flips)) for r in rows])
        )
    fig, ax = plt.subplots(figsize=(1.7 * len(rows) + 3.4, 0.45 * len(lines) + 1.6))
    for y, (_, cells) in enumerate(lines):
        for x, (verdict, flips) in enumerate(cells):
            color = VERDICT_COLORS.get(verdict, "white")
            edge, width = ("black", 2.5) if flips else ("0.85", 1.0)
            ax.add_patch(
                Rectangle(
                    (x + 0.04, y + 0.06), 0.92, 0.88, facecolor=color, edgecolor=edge, lw=width
                )
            )
            text = VERDICT_SHORT.get(verdict, "pending") + ("\n(flips)" if flips else "")
            dark = verdict in ("supported", "not supported")
            ax.text(x + 0.5, y + 0.5, text, ha="center", va="center", fontsize=7,
                    color="white" if dark else "0.2")  # fmt: skip
    ax.set_xlim(0, len(rows))
    ax.set_ylim(len(lines), 0)
    ax.set_xticks([x + 0.5 for x in range(len(rows))])
    robust = [r.robust if r.robust in ROBUSTNESS_WORDS else "robustness pending" for r in rows]
    ax.set_xticklabels(
        [f"claim {r.claim}\n{w}" for r, w in zip(rows, robust, strict=True)], fontsize=8
    )
    ax.xaxis.tick_top()
    ax.set_yticks([y + 0.5 for y in range(len(lines))])
    ax.set_yticklabels([label for label, _ in lines], fontsize=8)
    ax.tick_params(length=0)
    for side in ax.spines.values():
        side.set_visible(False)
    ax.axhline(2, color="0.3", lw=1)  # the baseline above, the readings below
    fig.suptitle(
        f"Robustness: each claim's verdict under each reading (Pendulum, seeds {seeds})",
        fontsize=10,
    )
    fig.tight_layout()
    return fig
