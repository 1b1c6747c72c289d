"""The figures: each sweep's learning curves or multipliers, and the report's own (the summary of
every tested statement, the constraints, each preference's lambda * d, the robustness grid). A
curve is the seed mean with a shaded 95% bootstrap CI; an arm equal to an earlier one seed for seed
is drawn as markers on it and named so.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only; never a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from mpac.plan.sweeps import Sweep  # noqa: E402
from mpac.report import claims as cl  # noqa: E402
from mpac.report.runs import RunSet, budget_text, left_out_notes, num_envs, seeds_text  # noqa: E402
from mpac.report.stats import bootstrap_curve  # noqa: E402
from mpac.runio import atomic_write  # noqa: E402

ENV_TITLES = {
    "pendulum": "Pendulum", "acrobot": "Acrobot", "cartpole": "CartPole",
    "ms_pacman": "Ms. Pac-Man", "beam_rider": "BeamRider", "breakout": "Breakout", "pong": "Pong",
    "seaquest": "Seaquest", "space_invaders": "Space Invaders", "qbert": "Qbert",
}  # fmt: skip
PREFERENCE_LABELS = {"entropy": "entropy", "conserve": "conserve", "reference": "BC (reference)",
                     "gail": "GAIL"}  # fmt: skip
COLORS = plt.get_cmap("tab10").colors
# one colour per variant in every figure; A2C, the baseline, is always black
VARIANT_COLORS = {
    "a2c": "black", "mpac": COLORS[0], "mpac-all": COLORS[3], "mpac-entropy": COLORS[2],
    "mpac-conserve": COLORS[1], "mpac-all-no-entropy": COLORS[2],
    "mpac-all-no-conserve": COLORS[1], "mpac-all-no-reference": COLORS[4],
    "mpac-all-no-gail": COLORS[5],
}  # fmt: skip
# and one line style per curve of a panel, so that curves that coincide stay visible
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 2)))
VERDICT_COLORS = {
    cl.REPRODUCED: "#1a9850", cl.PARTLY: "#91cf60", cl.CONTRADICTED: "#d73027",
    cl.INCONCLUSIVE: "#fdae61", cl.NOT_TESTED: "#bdbdbd", cl.PENDING: "white", "not run": "#f2f2f2",
}  # fmt: skip


def band(ax, x: np.ndarray, matrix: np.ndarray, label: str, color, index: int = 0,
         alpha: float = 0.15, seeds: bool = True) -> None:  # fmt: skip
    """The mean and CI band of a (seeds x points) matrix, its seeds in the label."""
    if matrix.size == 0:
        return
    mean, low, high, n = bootstrap_curve(matrix)
    label = f"{label} (n={int(n.max())})" if seeds else label
    ax.plot(x, mean, color=color, linestyle=LINESTYLES[index % len(LINESTYLES)], label=label,
            linewidth=1.6, zorder=3)  # fmt: skip
    ok = ~np.isnan(low)
    ax.fill_between(x[ok], low[ok], high[ok], color=color, alpha=alpha, linewidth=0)


def mean_band(ax, runs: list, column: Any, label: str, color, style: str = "-") -> None:
    """The seed mean of a metrics column (or of a function of a run's metrics) over env steps."""
    frames = [r.trained for r in runs]
    values = np.vstack([(column(m) if callable(column) else m[column]).to_numpy(dtype=np.float64)
                        for m in frames])  # fmt: skip
    band(ax, frames[0]["env_steps"].to_numpy(), values, label, color,
         LINESTYLES.index(style), seeds=False)  # fmt: skip


def footer(fig, lines: list[str], y: float = 0.005) -> float:
    """Write ``lines`` in 7 pt under the axes, wrapped to the figure's width; returns the share
    of the figure's height they take, so that the layout keeps the axes above them."""
    width = int(fig.get_figwidth() * 17)  # characters of 7 pt text across the figure
    text = "\n".join(textwrap.fill(line, width) for line in lines)
    fig.text(0.01, y, text, ha="left", va="bottom", fontsize=7, color="0.25")
    line_inches = 7 * 1.25 / 72  # a 7 pt line with matplotlib's default line spacing
    return 0.01 + (text.count("\n") + 1) * line_inches / fig.get_figheight()


def steps_label(runsets: list[RunSet]) -> str:
    n = num_envs(runsets)
    return f"env steps (all {n} parallel envs)" if n else "env steps"


def _panel(ax, title: str, runsets: list[RunSet], ylabel: str, title_size: int = 11) -> None:
    """A panel's title and axes: env steps in scientific notation, a grid."""
    ax.set_title(title, fontsize=title_size)
    ax.set_xlabel(steps_label(runsets), fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)
    if not ax.lines:
        ax.text(0.5, 0.5, "no runs yet", ha="center", va="center", transform=ax.transAxes,
                color="0.4")  # fmt: skip


def sweep_figure(sweep: Sweep, runsets: dict[tuple[str, str], RunSet], scale: str | None = None,
                 seeds: tuple[int, ...] | None = None):  # fmt: skip
    """A sweep's figure: its multipliers (kind ``lambdas``: a panel per env and variant, a band
    per preference) or its learning curves (a panel per env, a curve per variant), with its
    scale, budget and seeds, and the runs left out, under the axes."""
    scale = scale or sweep.reproduce_at
    pairs = [(e, v) for e in sweep.envs for v in sweep.variants]
    if sweep.kind == "lambdas":
        fig, axes = plt.subplots(1, len(pairs), figsize=(7.5 * len(pairs), 5.0), squeeze=False)
        for ax, (env, variant) in zip(axes.flat, pairs, strict=True):
            rs = runsets[(env, variant.id)]
            for i, pref in enumerate(variant.preferences):
                x, matrix = rs.curve_matrix(f"lambda/{pref}")
                band(ax, x, matrix, PREFERENCE_LABELS.get(pref, pref), COLORS[i % len(COLORS)], i)
            ax.set_yscale("symlog", linthresh=1e-4)  # entropy at 0, conserve near it: both seen
            _panel(ax, f"{ENV_TITLES.get(env, env)}: {variant.label}", [rs],
                   r"$\lambda_k$ (linear below $10^{-4}$)")  # fmt: skip
            if ax.lines:
                ax.legend(fontsize=9, loc="best")
        extra = "; lambda after each epoch"
    else:
        envs = list(sweep.envs)
        rows = math.ceil(len(envs) / 2)  # each panel carries its own legend
        fig, axes = plt.subplots(rows, 1 if len(envs) == 1 else 2, squeeze=False,
                                 figsize=(7.5, 5.0) if len(envs) == 1 else (11, 3.0 * rows))
        for ax, env in zip(axes.flat, envs, strict=False):
            _curves(ax, sweep, [runsets[(env, v.id)] for v in sweep.variants])
            _panel(ax, ENV_TITLES.get(env, env), [runsets[(env, v.id)] for v in sweep.variants],
                   "evaluation return")  # fmt: skip
            if ax.lines:
                ax.legend(fontsize=7 if len(envs) > 1 else 9, loc="best")
        for ax in list(axes.flat)[len(envs) :]:
            ax.axis("off")
        extra = ""
    fig.suptitle(sweep.title, fontsize=12)
    lines = [f"scale '{scale}': {budget_text(sweep, scale, runsets.values())}; seeds "
             f"{seeds_text(seeds or sweep.seeds[scale])}; mean over seeds, shaded 95% bootstrap "
             f"CI{extra}"]  # fmt: skip
    notes = left_out_notes([runsets[(e, v.id)] for e, v in pairs])
    if notes:
        more = f"; and {len(notes) - 6} more" if len(notes) > 6 else ""
        lines.append("left out: " + "; ".join(notes[:6]) + more)
    fig.tight_layout(rect=(0, footer(fig, lines), 1, 0.96 if sweep.kind == "lambdas" else 0.97))
    return fig


def _curves(ax, sweep: Sweep, runsets: list[RunSet]) -> None:
    """A curve per variant; one equal to an earlier one seed for seed as markers on it."""
    drawn: list[tuple[str, np.ndarray]] = []
    for i, (variant, rs) in enumerate(zip(sweep.variants, runsets, strict=True)):
        x, matrix = rs.curve_matrix("eval_return_mean")
        same = next((label for label, m in drawn if m.shape == matrix.shape and matrix.size
                     and np.array_equal(m, matrix, equal_nan=True)), None)  # fmt: skip
        color = VARIANT_COLORS.get(variant.id, COLORS[(i + 6) % len(COLORS)])
        if same:
            ax.plot(x, np.nanmean(matrix, axis=0), color=color, linestyle="none", marker="o",
                    markersize=4, markevery=max(1, len(x) // 25), zorder=4,
                    label=f"{variant.label} (n={rs.n}) = {same}, seed for seed")  # fmt: skip
            continue
        alpha = 0.15 if len(sweep.variants) <= 3 else 0.08  # many bands: keep lines legible
        band(ax, x, matrix, variant.label, color, i, alpha)
        drawn.append((variant.label, matrix))


def save_png(fig, path: Path) -> Path:
    """Write ``fig`` whole as a PNG with no software stamp (a rebuild is byte for byte the
    same), and close it."""
    atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=100,
                                             metadata={"Software": None}), "wb")  # fmt: skip
    plt.close(fig)
    return path


def write_figure(fig, prefix: str | Path) -> list[Path]:
    """``prefix.pdf`` and ``prefix.png``; returns the paths written."""
    paths = [Path(prefix).with_suffix(".pdf"), Path(prefix).with_suffix(".png")]
    for path in paths:
        atomic_write(path, lambda f, p=path: fig.savefig(f, format=p.suffix[1:], dpi=150), "wb")
    plt.close(fig)
    return paths


def summary_figure(claims: list[dict]) -> plt.Figure:
    """Every tested row of every claim that has an effect on a shared scale: the paired effect
    (or the constraint's slack, or the gap between multipliers) over its unit, with its 95%
    interval, the zero line and its margin, coloured by its state. Right of 0 favours the paper."""
    rows = [(c["number"], p, r) for c in claims for p in c["parts"] for chk in p["checks"]
            for r in chk["rows"] if r.get("norm") and not r.get("repeats")]  # fmt: skip
    fig, ax = plt.subplots(figsize=(9, 0.32 * len(rows) + 1.6))
    labels = []
    for y, (number, part, r) in enumerate(rows):
        n = r["norm"]
        ax.plot([n["low"], n["high"]], [y, y], color=VERDICT_COLORS[r["state"]], lw=2.5)
        ax.plot(n["mean"], y, "o", color=VERDICT_COLORS[r["state"]], markeredgecolor="black", ms=5)
        if n.get("margin") is not None:
            ax.plot(n["margin"], y, "|", color="0.3", ms=10)
        labels.append(f"{number}{' (ours)' if part['ours'] else ''}: {r['label']}"[:70])
    ax.axvline(0, color="black", lw=0.8)
    ax.set_yticks(range(len(rows)), labels, fontsize=7)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    lo = min([-0.2] + [r["norm"]["low"] for *_, r in rows])
    hi = max([0.2] + [r["norm"]["high"] for *_, r in rows])
    ax.set_xlim(max(lo, -1.5) * 1.05, min(hi, 1.5) * 1.05)  # a far interval runs off the edge
    ax.set_xlabel("effect in the paper's favour, over its unit (returns: the observed range;\n"
                  "a constraint: its threshold; lambdas: lambda_reference's)",
                  fontsize=8)  # fmt: skip
    handles = [plt.Line2D([], [], color=c, lw=3, label=s) for s, c in VERDICT_COLORS.items()
               if any(r["state"] == s for *_, r in rows)]  # fmt: skip
    handles.append(plt.Line2D([], [], color="0.3", marker="|", ls="none", ms=10, label="margin"))
    ax.legend(handles=handles, fontsize=7, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Every tested statement: effect [95% CI], claim by claim", fontsize=11)
    fig.tight_layout()
    return fig


def constraints_figure(ctx) -> plt.Figure:
    """Each constraint of claim 1 (M-PAC (all four) and Fig. 1b's M-PAC) against its threshold
    over training: seed mean and 95% band, the threshold and its tolerance."""
    groups = [ctx.of(cl.Group("fig1a", "mpac-all")), ctx.of(cl.Group("fig1b", "mpac"))]
    cells = [(g, p) for g in groups for p in g.variant.preferences]
    rows = math.ceil(len(cells) / 3)
    fig, axes = plt.subplots(rows, 3, figsize=(12, 3.2 * rows), squeeze=False)
    for ax, (g, pref) in zip(axes.flat, cells, strict=False):
        mean_band(ax, list(g.runs.values()), f"violation/{pref}", "constraint value", "tab:blue")
        threshold = g.threshold(pref)
        ax.axhline(threshold, color="black", ls="--", lw=1, label="threshold")
        ax.axhline(threshold * (1 + cl.CONSTRAINT_TOLERANCE), color="0.4", ls=":", lw=1,
                   label=f"threshold + {cl.CONSTRAINT_TOLERANCE:.0%}")  # fmt: skip
        _panel(ax, f"{g.variant.label}: {PREFERENCE_LABELS.get(pref, pref)}", [g], "", 9)
    axes.flat[0].legend(fontsize=7)
    for ax in list(axes.flat)[len(cells) :]:
        ax.axis("off")
    fig.suptitle("Each constraint against its threshold over training (Pendulum, mean over seeds, "
                 "95% band)", fontsize=11)  # fmt: skip
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig


def weights_figure(group: RunSet, entropy_coef: float = 0.1) -> plt.Figure:
    """Each preference's term in the loss, lambda * d, against the policy-gradient term |L_pi|
    and the entropy term entropy_coef * H, over training (seed means, log scale)."""
    runs = list(group.runs.values())
    fig, ax = plt.subplots(figsize=(8, 4.8))
    if all("loss/policy" in r.metrics for r in runs):
        mean_band(ax, runs, lambda m: m["loss/policy"].abs(), "|policy loss|", "black")
    mean_band(ax, runs, lambda m: entropy_coef * m["loss/entropy"],
               f"entropy term ({entropy_coef} H)", "0.5", "--")  # fmt: skip
    for i, pref in enumerate(group.variant.preferences):
        term = lambda m, p=pref: (m[f"lambda/{p}"] * m[f"violation/{p}"]).clip(lower=0)  # noqa: E731
        mean_band(ax, runs, term, f"λ·d, {PREFERENCE_LABELS.get(pref, pref)}", COLORS[i + 1])
    ax.set_yscale("symlog", linthresh=1e-6)  # a term at 0 stays on the axis
    _panel(ax, f"Pendulum, {group.variant.label}: each preference's λ·d against the policy's "
           f"terms (n={group.n})", [group], "term in the loss (linear below 1e-6)", 10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def study_figure(study) -> plt.Figure:
    """The robustness study as a grid: a row per reading (the baseline's first), a column per
    claim, each cell its verdict's colour; a black frame where the reading changes it."""
    rows, seeds = study.rows, seeds_text(study.seeds)
    lines = [("baseline, every seed", [(r.baseline.verdict, False) for r in rows]),
             (f"baseline, seeds {seeds}", [(r.on_seeds.verdict, False) for r in rows])]  # fmt: skip
    for i, reading in enumerate(study.readings):
        lines.append((reading["label"], [(r.cells[i].verdict, bool(r.cells[i].changes))
                                          for r in rows]))  # fmt: skip
    fig, ax = plt.subplots(figsize=(1.7 * len(rows) + 3.4, 0.45 * len(lines) + 1.6))
    for y, (_, cells) in enumerate(lines):
        for x, (verdict, changes) in enumerate(cells):
            edge, width = ("black", 2.5) if changes else ("0.85", 1.0)
            ax.add_patch(Rectangle((x + 0.04, y + 0.06), 0.92, 0.88, lw=width, edgecolor=edge,
                                   facecolor=VERDICT_COLORS.get(verdict, "white")))  # fmt: skip
            text = verdict.replace(" ", "\n", 1) + ("\n(changes)" if changes else "")
            ax.text(x + 0.5, y + 0.5, text, ha="center", va="center", fontsize=7)
    ax.set_xlim(0, len(rows))
    ax.set_ylim(len(lines), 0)
    ax.set_xticks([x + 0.5 for x in range(len(rows))],
                  [f"claim {r.claim}\n{r.robust}" for r in rows], fontsize=8)  # fmt: skip
    ax.xaxis.tick_top()
    ax.set_yticks([y + 0.5 for y in range(len(lines))], [label for label, _ in lines], fontsize=8)
    ax.tick_params(length=0)
    for side in ax.spines.values():
        side.set_visible(False)
    ax.axhline(2, color="0.3", lw=1)  # the baseline above, the readings below
    fig.suptitle(f"Robustness: each claim's verdict under each reading (Pendulum, seeds {seeds})",
                 fontsize=10)  # fmt: skip
    fig.tight_layout()
    return fig
