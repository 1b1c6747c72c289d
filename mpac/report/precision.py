"""fp32 against bf16 autocast on ALE, as ``python -m bench.precision`` wrote it under
``results/bench/`` (``precision_ale.csv``: per env and score the paired difference bf16 - fp32
and P(bf16 > fp32) with their intervals; ``precision_ale_curves.csv``: every evaluation of every
run): read for the report's appendix and drawn as its figure. No number here is typed in."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

STEM = "precision_ale"
COLORS = {"fp32": "black", "bf16": "tab:orange"}


def load(bench: str | Path) -> dict[str, Any] | None:
    """The comparison and the curves, or None when the files are not there."""
    summary, curves = Path(bench) / f"{STEM}.csv", Path(bench) / f"{STEM}_curves.csv"
    if not (summary.exists() and curves.exists()):
        return None
    rows = pd.read_csv(summary).to_dict("records")
    for r in rows:  # the rule: the paired interval covers 0 and that of P(bf16 > fp32) 0.5
        covers = r["diff_low"] <= 0 <= r["diff_high"], r["p_low"] <= 0.5 <= r["p_high"]
        r["no_difference"] = all(covers)
    curve = pd.read_csv(curves)
    per_run = curve.groupby(["env", "precision", "seed"])
    return {"rows": rows, "envs": list(dict.fromkeys(curve["env"])),
            "precisions": list(dict.fromkeys(curve["precision"])), "runs": per_run.ngroups,
            "seeds": int(curve["seed"].nunique()), "epochs": int(curve["epoch"].max()),
            "steps": int(per_run["env_steps"].max().median()), "curves": curve}  # fmt: skip


def figure(found: dict[str, Any]):
    """One panel per env: mean evaluation return over seeds of each precision, 95% band."""
    from mpac.report.figures import ENV_TITLES, band, plt

    envs, curve = found["envs"], found["curves"]
    fig, axes = plt.subplots(1, len(envs), figsize=(5.5 * len(envs), 4.0), squeeze=False)
    for ax, env in zip(axes.flat, envs, strict=True):
        for i, precision in enumerate(found["precisions"]):
            runs = curve[(curve["env"] == env) & (curve["precision"] == precision)]
            table = runs.pivot(index="seed", columns="env_steps", values="eval_return_mean")
            x, matrix = table.columns.to_numpy(), table.to_numpy(dtype=np.float64)
            band(ax, x, matrix, precision, COLORS.get(precision, f"C{i}"), i)
        ax.set(title=ENV_TITLES.get(env, env), xlabel="env steps (all parallel envs)",
               ylabel="evaluation return")  # fmt: skip
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"fp32 against bf16 autocast, our A2C ({found['seeds']} seeds)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return fig
