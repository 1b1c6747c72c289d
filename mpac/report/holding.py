"""Whether the multipliers hold their constraints: the paper's projected SGD against the PID
reading of the robustness study (``readings.yaml``, ``pid``), arm by arm and constraint by
constraint, on the study's seeds. A constraint a run violates is *held* where it settles within
threshold + tolerance (the report's rule) by :data:`SETTLE_BY` of training and stays there; the
PID reading holds it where that is so in :data:`HELD_SEEDS` of the seeds. GAIL's violation is
also tabled against its own lambda, to show whether any weight meets it."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from mpac.report.claims import CONSTRAINT_TOLERANCE, Context, Group, constraint_over_training
from mpac.report.runs import Run, RunSet
from mpac.report.study import READINGS, STUDY, on_seeds

READING = "pid"
FIXED = "gail_weight"  # the sweep of M-PAC (GAIL) with lambda_GAIL held at fixed values
CAPPED = "gail_capped"  # the arms with GAIL under PID, lambda_GAIL capped (anti-windup)
BASELINES = ("fig1a", "fig1b", "fig2")  # where the SGD arms the reading stands in for are run
SETTLE_BY = 0.2  # a held constraint has settled by this share of training
HELD_SEEDS = 4  # of the study's five
LAMBDA_BINS = (0.0, 0.1, 1.0, 10.0, 100.0, np.inf)  # GAIL's lambda, for its violation per bin
ENTROPY_COEF = 0.1  # A2C's, the entropy term's weight (mpac/conf/algo/a2c.yaml)


def baseline_group(ctx: Context, variant: str) -> Group | None:
    return next((Group(a, variant) for a in BASELINES
                 if ("pendulum", variant) in ctx.runsets.get(a, {})), None)  # fmt: skip


def over_threshold(m: pd.DataFrame, pref: str) -> pd.Series:
    """An epoch's violation of ``pref`` over its threshold."""
    return m[f"violation/{pref}"] / m[f"threshold/{pref}"]


def weight_ratios(runs: list[Run], pref: str) -> dict[str, float]:
    """The mean over epochs of the seed mean of lambda * d, against the entropy term (0.1 H)
    and the policy term |L_pi| (a mean: a held constraint's lambda is 0 in most epochs)."""
    frames = [r.trained for r in runs]
    if not all({"loss/entropy", "loss/policy"} <= set(m.columns) for m in frames):
        return {"entropy": np.nan, "policy": np.nan}  # runs that log no loss terms
    term = np.nanmean([(m[f"lambda/{pref}"] * m[f"violation/{pref}"]).clip(lower=0).to_numpy()
                       for m in frames], axis=0)  # fmt: skip
    entropy = np.nanmean([ENTROPY_COEF * m["loss/entropy"].to_numpy() for m in frames], axis=0)
    policy = np.nanmean([m["loss/policy"].abs().to_numpy() for m in frames], axis=0)
    return {"entropy": float(np.nanmean(term / entropy)),
            "policy": float(np.nanmean(term / policy))}  # fmt: skip


def holds(runs: list[Run], pref: str) -> dict[str, Any]:
    """One group's constraint: the share of epochs within, the seeds that violate it, that
    settle by SETTLE_BY of training, and the median settle epoch."""
    over = [constraint_over_training(r, pref, CONSTRAINT_TOLERANCE) for r in runs]
    epochs = max((o["epochs"] for o in over), default=0)
    violated = [o for o in over if o["within"] < o["epochs"]]
    settled = [o["settled"] for o in violated if o["settled"] is not None]
    by = [s for s in settled if s <= SETTLE_BY * epochs]
    return {"within_share": sum(o["within"] for o in over) / max(sum(o["epochs"] for o in over), 1),
            "n": len(runs), "violated": len(violated), "settled_by": len(by),
            "settled": float(np.median(settled)) if settled else None,
            "never_settled": len(violated) - len(settled), **weight_ratios(runs, pref)}  # fmt: skip


def is_held(h: dict[str, Any]) -> bool | None:
    """Held: in HELD_SEEDS seeds, not violated or settled by SETTLE_BY; None if never violated."""
    return None if not h["violated"] else h["n"] - h["violated"] + h["settled_by"] >= HELD_SEEDS


def gail_by_lambda(sides: dict[str, list[RunSet]]) -> list[dict[str, Any]]:
    """GAIL's violation against its lambda in the same epoch, over every epoch of each side's
    groups: per range of lambda, the epochs, the median violation over its threshold and the
    share within threshold + tolerance."""
    bins = list(zip(LAMBDA_BINS[:-1], LAMBDA_BINS[1:], strict=True))
    out = [{"label": f"{low:g} and above" if np.isinf(high) else f"{low:g} to {high:g}"}
           for low, high in bins]  # fmt: skip
    for side, groups in sides.items():
        points = pd.concat([r.trained for g in groups for r in g.runs.values()])
        lam, ratio = points["lambda/gail"], over_threshold(points, "gail")
        for row, (low, high) in zip(out, bins, strict=True):
            inside = (lam >= low) & (lam < high)
            row[side] = {"epochs": int(inside.sum()), "median": float(ratio[inside].median()),
                         "within": float((ratio[inside] <= 1 + CONSTRAINT_TOLERANCE).mean())
                         } if inside.any() else None  # fmt: skip
    return [row for row in out if any(row.get(side) for side in sides)]


def complete_groups(ctx: Context, artefact: str) -> list[RunSet] | None:
    """The artefact's groups, or None without its sweep or while any of its runs is missing."""
    if artefact not in ctx.plan.sweeps:
        return None
    groups = list(ctx.runsets[artefact].values())
    return groups if all(g.n and g.n >= len(g.seeds) for g in groups) else None


def fixed_weights(ctx: Context) -> list[dict[str, Any]] | None:
    """GAIL's constraint with its lambda held fixed (the FIXED sweep), weight by weight: whether
    any weight holds it; None without the sweep or while its runs are not all there."""
    groups = complete_groups(ctx, FIXED)
    if groups is None:
        return None
    out = []
    for group in groups:
        runs = list(group.runs.values())
        points = pd.concat([r.trained for r in runs])
        out.append({"label": group.variant.label,
                    "lambda": float(runs[0].metrics["lambda/gail"].iloc[-1]),
                    "median": float(over_threshold(points, "gail").median()),
                    **holds(runs, "gail")})  # fmt: skip
    return sorted(out, key=lambda row: row["lambda"])


def capped(ctx: Context) -> dict[str, Any] | None:
    """The arms with GAIL under PID with lambda_GAIL capped (the CAPPED sweep), constraint by
    constraint, and the largest lambda_GAIL they reached; None without the sweep or while its
    runs are not all there."""
    groups = complete_groups(ctx, CAPPED)
    if groups is None:
        return None
    rows, top = [], 0.0
    for group in groups:
        runs = list(group.runs.values())
        top = max(top, *(float(r.metrics["lambda/gail"].max()) for r in runs))
        for pref in group.variant.preferences:
            h = holds(runs, pref)
            rows.append({"arm": group.variant.label, "preference": pref, **h, "held": is_held(h)})
    rows = [r for r in rows if r["held"] is not None]
    others = [r for r in rows if r["preference"] != "gail"]
    return {"rows": rows, "lambda_gail_max": top,
            "others_held": [sum(r["held"] for r in others), len(others)]}  # fmt: skip


def holding(ctx: Context) -> dict[str, Any] | None:
    """Arm by arm, each constraint under the paper's update and under the PID reading (the
    study's seeds); None while the reading's runs are not all there."""
    reading = next((r for r in READINGS if r.id == READING), None)
    if reading is None or STUDY not in ctx.plan.sweeps:
        return None
    seeds = ctx.plan.sweeps[STUDY].seeds[ctx.plan.scale_of(STUDY, ctx.at)]
    narrow, rows, with_gail = on_seeds(ctx, tuple(seeds)), [], {"sgd": [], "pid": []}
    groups: dict[str, dict[str, RunSet]] = {}  # variant -> {"sgd": RunSet, "pid": RunSet}
    seen: dict[tuple, str] = {}
    for variant, pid_group in reading.runs:
        base = baseline_group(narrow, variant)
        pid, sgd = narrow.of(pid_group), narrow.of(base) if base else None
        if sgd is None or min(pid.n, sgd.n) < len(seeds):
            return None
        groups[variant] = {"sgd": sgd, "pid": pid}
        arm, gail_arm = sgd.variant.label, "gail" in pid.variant.preferences
        for pref in pid.variant.preferences:
            # two arms whose runs are one set on both sides, seed for seed, are counted once
            # (an entropy lambda that stays 0 leaves M-PAC without entropy as M-PAC (all four))
            column = f"violation/{pref}"
            first = seen.setdefault((pref, sgd.fingerprint(column), pid.fingerprint(column)), arm)
            p = holds(list(pid.runs.values()), pref)
            rows.append({"arm": arm, "preference": pref, "gail_arm": gail_arm,
                         "same_as": None if first == arm else first,
                         "sgd": holds(list(sgd.runs.values()), pref), "pid": p,
                         "held": is_held(p)})  # fmt: skip
        if gail_arm:
            with_gail["sgd"].append(sgd)
            with_gail["pid"].append(pid)
    violated = {r["preference"] for r in rows if r["pid"]["violated"] or r["sgd"]["violated"]}
    never = sorted({r["preference"] for r in rows} - violated)
    rows = [r for r in rows if r["preference"] not in never]
    judged = [r for r in rows if r["held"] is not None and r["same_as"] is None]

    def tally(with_gail: bool) -> list[int]:
        arms = [r["held"] for r in judged if r["gail_arm"] == with_gail]
        return [sum(arms), len(arms)]

    return {"seeds": list(seeds), "groups": groups, "settle_by": SETTLE_BY,
            "held_seeds": HELD_SEEDS, "tolerance": CONSTRAINT_TOLERANCE, "rows": rows,
            "held": sum(r["held"] for r in judged), "judged": len(judged), "never": never,
            "not_held": sorted({r["preference"] for r in judged if not r["held"]}),
            "without_gail": tally(False), "with_gail": tally(True),
            "gail": gail_by_lambda(with_gail) if with_gail["pid"] else [],
            "fixed": fixed_weights(ctx), "capped": capped(ctx)}  # fmt: skip


# (arm, constraint) panels of the figure: conserve alone with entropy, the reference without and
# with GAIL, and GAIL with all four
PANELS = (("mpac", "conserve"), ("mpac-all-no-gail", "reference"), ("mpac-all", "reference"),
          ("mpac-all", "gail"))  # fmt: skip
SIDES = (("sgd", "paper's SGD", "tab:blue"), ("pid", "PID", "tab:red"))


def _axes(ax, title: str, xlabel: str, ylabel: str | None = None) -> None:
    """A panel's labels in small type, and a grid."""
    ax.set_title(title, fontsize=9)
    if ylabel is not None:
        ax.set_ylabel(ylabel, fontsize=8)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)


def figure(found: dict[str, Any]):
    """Each constraint over its threshold under both updates; GAIL's violation against its
    lambda; conserve's lambda * d against the entropy term."""
    import matplotlib.pyplot as plt

    from mpac.report.figures import mean_band, steps_label

    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    groups = found["groups"]
    for ax, (variant, pref) in zip(axes.flat, PANELS, strict=False):
        for side, label, color in SIDES:
            g = groups[variant][side]
            mean_band(ax, list(g.runs.values()), lambda m, p=pref: over_threshold(m, p), label,
                      color)  # fmt: skip
        ax.axhline(1, color="black", ls="--", lw=1, label="threshold")
        ax.axhline(1 + found["tolerance"], color="0.4", ls=":", lw=1,
                   label=f"threshold + {found['tolerance']:.0%}")
        last = max(r.metrics["env_steps"].max() for r in groups[variant]["pid"].runs.values())
        ax.axvline(found["settle_by"] * last, color="0.6", lw=0.8)
        if pref == "gail":  # its violation goes below 0: linear near it
            ax.set_yscale("symlog", linthresh=1)
        else:
            ax.set_yscale("log")
        _axes(ax, f"{groups[variant]['sgd'].variant.label}: {pref}",
              steps_label([groups[variant]["pid"]]), "violation / threshold")  # fmt: skip
    axes.flat[0].legend(fontsize=7)
    ax = axes.flat[4]
    for side, label, color in SIDES:
        for variant, pair in groups.items():
            if "gail" in pair[side].variant.preferences:
                for r in pair[side].runs.values():
                    m = r.trained
                    ax.scatter(m["lambda/gail"].clip(lower=1e-4), over_threshold(m, "gail"), s=3,
                               color=color, alpha=0.3,
                               label=label if variant == "mpac-all" and r.seed == 0 else None)
    ax.axhline(1, color="black", ls="--", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=1)
    _axes(ax, "GAIL's violation against its λ (every epoch, arms with GAIL)",
          "lambda_GAIL (epoch end; 0 drawn at 1e-4)", "GAIL violation / threshold")
    ax.legend(fontsize=7, markerscale=4)
    ax = axes.flat[5]
    for side, label, color in SIDES:
        runs = list(groups["mpac"][side].runs.values())
        if not all("loss/entropy" in r.metrics for r in runs):
            continue
        mean_band(ax, runs, lambda m: (m["lambda/conserve"] * m["violation/conserve"]).clip(
            lower=0) / (ENTROPY_COEF * m["loss/entropy"]), f"{label}", color)
    ax.set_yscale("symlog", linthresh=1e-6)
    _axes(ax, f"{groups['mpac']['sgd'].variant.label}:\nconserve's λ·d / entropy term",
          steps_label([groups["mpac"]["pid"]]))
    ax.legend(fontsize=7)
    fig.suptitle(f"Do the multipliers hold their constraints? The paper's SGD against PID "
                 f"(Pendulum, seeds {found['seeds'][0]}-{found['seeds'][-1]}, mean and 95% band; "
                 f"grey line: {found['settle_by']:.0%} of training)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
