"""The precision evidence of issue 14 in the report: fp32 against bf16 autocast on ALE.

ALE trains in bf16 by default (``env.precision`` in ``mpac/conf/env/_atari.yaml``) because
``python -m bench.precision`` found no detectable difference from fp32. This module reads what
that command wrote under ``results/bench/`` (``<stem>.csv``: per env and score, the paired
difference bf16 - fp32 and P(bf16 > fp32) with their intervals; ``<stem>_curves.csv``: every
evaluation of every run; ``<stem>.md``: the command line) and words it as a section of the
report, with a figure of the curves. No number here is typed in; only where the runs were made
(:data:`ALE_PRECISION`), which the files do not record.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from mpac.report.figures import ENV_TITLES, _band, plt, save_png
from mpac.report.render import fmt, fmt_est
from mpac.report.stats import Estimate

SCORES = {"area": "area (mean of the evaluations after step 0)", "final": "final evaluation"}
PRECISION_COLORS = {"fp32": "black", "bf16": "tab:orange"}


@dataclass(frozen=True)
class PrecisionEvidence:
    """One ``bench.precision`` output under ``results/bench/`` and where its runs were made."""

    stem: str
    made_at: str  # the commit its runs' summary.json name as code_version
    made_how: str  # what differs there from the committed runs


# The runs' summary.json (in the command's --runs-dir, not committed) name code version
# 3b3f0a4: fused Adam and bf16 in acting, before the seeding scheme of issue 15 was merged.
ALE_PRECISION = PrecisionEvidence(
    stem="precision_ale",
    made_at="3b3f0a4",
    made_how="with the old seeding (before mpac/seeding.py, issue 15) and no numerics version",
)


def no_difference(row: dict[str, Any]) -> bool:
    """The rule of issue 14: the paired difference's interval covers 0 and P(bf16 > fp32)'s
    covers 0.5."""
    return bool(row["diff_low"] <= 0 <= row["diff_high"] and row["p_low"] <= 0.5 <= row["p_high"])


def load(bench: str | Path, evidence: PrecisionEvidence = ALE_PRECISION) -> dict[str, Any] | None:
    """The comparison, the curves and the command, or None when the files are not there."""
    bench = Path(bench)
    summary = bench / f"{evidence.stem}.csv"
    curves = bench / f"{evidence.stem}_curves.csv"
    if not (summary.exists() and curves.exists()):
        return None
    rows = pd.read_csv(summary).to_dict("records")
    for row in rows:
        row["no_difference"] = no_difference(row)  # recomputed from the intervals printed
    curve = pd.read_csv(curves)
    per_run = curve.groupby(["env", "precision", "seed"])
    md = bench / f"{evidence.stem}.md"
    command = next(
        (
            line.removeprefix("Command: ").strip().strip("`")
            for line in (md.read_text().splitlines() if md.exists() else [])
            if line.startswith("Command: ")
        ),
        "",
    )
    return {
        "stem": evidence.stem,
        "rows": rows,
        "envs": list(dict.fromkeys(curve["env"])),
        "precisions": list(dict.fromkeys(curve["precision"])),
        "runs": per_run.ngroups,
        "seeds": int(curve["seed"].nunique()),
        "epochs": int(curve["epoch"].max()),
        "steps": int(per_run["env_steps"].max().median()),
        "command": command,
        "curves": curve,
    }


def figure(found: dict[str, Any], path: Path) -> Path:
    """One panel per env: mean evaluation return over seeds of each precision, 95% band."""
    envs = found["envs"]
    fig, axes = plt.subplots(1, len(envs), figsize=(5.5 * len(envs), 4.0), squeeze=False)
    curve = found["curves"]
    for ax, env in zip(axes.flat, envs, strict=True):
        for i, precision in enumerate(found["precisions"]):
            runs = curve[(curve["env"] == env) & (curve["precision"] == precision)]
            table = runs.pivot(index="seed", columns="env_steps", values="eval_return_mean")
            x, matrix = table.columns.to_numpy(), table.to_numpy(dtype=np.float64)
            _band(ax, x, matrix, precision, PRECISION_COLORS.get(precision, f"C{i}"), i)
        ax.set_title(ENV_TITLES.get(env, env), fontsize=11)
        ax.set_xlabel("env steps (all parallel envs)", fontsize=8)
        ax.set_ylabel("evaluation return", fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(
        f"fp32 against bf16 autocast, our A2C ({found['seeds']} seeds, mean and 95% bootstrap "
        f"band; results/bench/{found['stem']}_curves.csv)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return save_png(fig, path)


def _est(row: dict[str, Any], key: str, low: str, high: str, digits: int = 3) -> str:
    return fmt_est(Estimate(row[key], row[low], row[high], int(row["seeds"])), digits)


def section(
    found: dict[str, Any] | None,
    evidence: PrecisionEvidence = ALE_PRECISION,
    figure_name: str | None = None,
) -> str:
    """The report's section on the precision evidence, as Markdown."""
    title = "## Appendix: bf16 against fp32 on ALE (issue 14)"
    if found is None:
        return f"{title}\n\nNo precision evidence under results/bench/ ({evidence.stem}.csv).\n"
    rows = found["rows"]
    differ = [f"{r['env']} / {r['score']}" for r in rows if not r["no_difference"]]
    verdict = (
        "**no detectable difference** on either score of any game"
        if not differ
        else "**a detectable difference** on " + ", ".join(differ)
    )
    table = [
        "| game | score | fp32, mean ± std | bf16, mean ± std | bf16 - fp32, mean paired "
        "difference [95% CI] | P(bf16 > fp32) [95% CI] | seeds | no detectable difference |",
        "|---|---|---:|---:|---:|---:|---:|---|",
        *(
            f"| {ENV_TITLES.get(r['env'], r['env'])} | {SCORES.get(r['score'], r['score'])} "
            f"| {fmt(r['fp32_mean'])} ± {fmt(r['fp32_std'])} "
            f"| {fmt(r['bf16_mean'])} ± {fmt(r['bf16_std'])} "
            f"| {_est(r, 'diff', 'diff_low', 'diff_high')} "
            f"| {_est(r, 'p_bf16_better', 'p_low', 'p_high', 2)} | {r['seeds']} "
            f"| {'yes' if r['no_difference'] else 'no'} |"
            for r in rows
        ),
    ]
    expected = len(found["envs"]) * len(found["precisions"]) * found["seeds"]
    games = ", ".join(ENV_TITLES.get(e, e) for e in found["envs"])
    parts = [
        title,
        "",
        "ALE trains in bf16 autocast (channels-last, in acting and in the update) by default "
        "(mpac/conf/env/_atari.yaml), on the evidence of this comparison with fp32: our A2C on "
        f"{games}, {found['seeds']} seeds of each precision, {found['epochs']} epochs and "
        f"{found['steps']:,} agent steps a run. Made by "
        f"`{found['command']}` (bench/README.md) into "
        f"results/bench/{found['stem']}.{{md,csv}} and {found['stem']}_curves.csv, which this "
        f"section reads. Its runs were made at commit {evidence.made_at}, {evidence.made_how}: "
        "they are not the committed runs, and the rerun does not remake them.",
        "",
        "The rule (issue 14): no detectable difference where the interval of the mean paired "
        "difference bf16 - fp32 (seed by seed, 95% percentile bootstrap) covers 0 and that of "
        "P(bf16 > fp32) (rliable's, stratified bootstrap) covers 0.5, on the area and on the "
        "final score.",
        "",
        *table,
        "",
        f"Verdict: {verdict} ({found['runs']} of {expected} runs).",
        "",
    ]
    if figure_name:
        parts += [f"![{figure_name}](reproduction/{figure_name}.png)", ""]
    return "\n".join(parts)
