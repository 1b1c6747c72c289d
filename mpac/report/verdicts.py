"""Every result of the report, computed once into ``claims.json``: the measures each claim names,
the state of each check on the verdict scale, each claim's verdict and confidence. Templates only
word what is here. Groups that share seeds are compared paired (:mod:`.scores`); confidence falls
a level for each failing caveat and for weak evidence (an interval off 0 with a Wilcoxon p > 0.05).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mpac.plan.check import PLACEHOLDER_DEMOS, entropy_bound
from mpac.plan.sweeps import REPRODUCTION, Cell, Plan, load_sweeps, train_overrides
from mpac.report import claims as cl
from mpac.report import scores as sc
from mpac.report.claims import CONTRADICTED, INCONCLUSIVE, NOT_TESTED, PARTLY, PENDING, REPRODUCED
from mpac.report.runs import RunSet, load_groups, num_envs, read_run
from mpac.report.scores import BETTER, IDENTICAL, WORSE
from mpac.report.stats import Estimate, bootstrap_ci, iqm_ci
from mpac.report.table import load_published

LEVELS = ("low", "medium", "high")


@dataclass
class Context:
    """Every sweep's runs at its reproduction scale (or at ``at``), and the published Table 1."""

    plan: Plan
    results: Path
    runsets: dict[str, dict[tuple[str, str], RunSet]]
    published: Any = None
    at: str = REPRODUCTION

    def of(self, g: cl.Group) -> RunSet:
        return self.runsets[g.artefact][(g.env, g.variant)]

    def scale(self, artefact: str) -> str:
        return self.plan.scale_of(artefact, self.at)


def load_context(results: str | Path = "results", sweeps: str | Path = "sweeps",
                 published: str | Path | None = "paper/published_table1.csv",
                 scale: str = REPRODUCTION) -> Context:  # fmt: skip
    """Every sweep's runs at ``scale`` (by default each at its ``reproduce_at``)."""
    plan = load_sweeps(sweeps)
    runsets = load_groups(plan, list(plan.sweeps), results, scale)
    table = None if published is None else load_published(published)
    return Context(plan, Path(results), runsets, table, scale)


# --- measures -----------------------------------------------------------------------------------


def measure_compare(m: cl.Compare, ctx: Context) -> sc.Compared:
    x = ctx.of(m.x)
    if m.y is None:  # final against step-0 evaluations of the same runs: paired by run
        return sc.learned(x, m.x_name)
    score = sc.final_score if m.score == "final_score" else sc.area(m.score.removeprefix("area_"))
    return sc.compared(x, ctx.of(m.y), score, m.x_name, m.y_name)


def each_env(m: cl.EachEnv, env: str) -> cl.Compare:
    y = None if m.y is None else cl.Group(m.artefact, m.y, env)
    x_name, y_name = m.x_name.format(env=env), m.y_name.format(env=env)
    return cl.Compare(cl.Group(m.artefact, m.x, env), y, m.score, x_name, y_name)


def lambda_follows_violation(run, pref: str) -> tuple[int, int]:
    """(agreeing epochs, epochs with a violation off its threshold): projected gradient ascent
    raises lambda while the epoch's constraint exceeds the threshold and lowers it (to no less
    than 0) while it is below."""
    lam, value, threshold = (run.metrics[f"{k}/{pref}"].to_numpy(dtype=np.float64)
                             for k in ("lambda", "violation", "threshold"))  # fmt: skip
    now, before, value, threshold = lam[1:], lam[:-1], value[1:], threshold[1:]
    # an idle multiplier (at 0 with its constraint met) agrees whatever the rule: not counted
    idle = (value < threshold) & (now == 0.0) & (before == 0.0)
    in_play = ~np.isnan(value) & (value != threshold) & ~idle
    delta = now - before
    agree = np.where(value > threshold, delta > 0, (delta < 0) | (now == 0.0))
    return int((agree & in_play).sum()), int(in_play.sum())


def constraint_over_training(run, pref: str, tolerance: float) -> dict[str, Any]:
    """One run's constraint: epochs within threshold * (1 + tolerance), the first epoch after
    which it stays within, whether lambda engaged (rose above 0 in a violated epoch), the epochs
    with lambda above 0, and whether lambda returned to 0 after it first left it."""
    m = run.metrics[run.metrics["env_steps"] > 0]
    lam_all = run.metrics[f"lambda/{pref}"].to_numpy(dtype=np.float64)
    lam, value, threshold = (m[f"{k}/{pref}"].to_numpy(dtype=np.float64)
                             for k in ("lambda", "violation", "threshold"))  # fmt: skip
    epochs = m["epoch"].to_numpy()
    within = value <= threshold * (1 + tolerance)
    outside = np.flatnonzero(~within)
    first = outside[-1] + 1 if len(outside) else 0  # within from here to the end
    rose = np.diff(lam_all)[-len(lam) :] > 0 if len(lam) else np.array([], dtype=bool)
    left = np.flatnonzero(lam_all > 0)
    return {"within": int(within.sum()), "epochs": len(within),
            "settled": int(epochs[first]) if first < len(epochs) else None,
            "engaged": bool(np.any(rose & (lam > 0) & (value > threshold))),
            "active": int((lam > 0).sum()),
            "returned": bool(len(left) and (lam_all[left[0] :] == 0).any())}  # fmt: skip


def measure_constraints(m: cl.Constraints, ctx: Context) -> dict[str, Any]:
    rows, seen = [], {}
    for g in map(ctx.of, m.groups):
        for pref in (p for p in g.variant.preferences if g.n and (not m.prefs or p in m.prefs)):
            cols = [f"lambda/{pref}", f"violation/{pref}"]
            # two groups whose runs are one set, seed for seed, are counted once
            fingerprint = (pref, tuple((s, r.metrics[cols].to_numpy().tobytes())
                                       for s, r in sorted(g.runs.items())))  # fmt: skip
            same_as = seen.setdefault(fingerprint, g.variant.label)
            final_value = sc.scores(g, sc.column_window(f"violation/{pref}"))
            threshold = float(next(iter(g.runs.values())).metrics[f"threshold/{pref}"].iloc[0])
            counts = [lambda_follows_violation(r, pref) for r in g.runs.values()]
            over = [constraint_over_training(r, pref, m.tolerance) for r in g.runs.values()]
            total = {k: sum(o[k] for o in over)
                     for k in ("within", "epochs", "engaged", "active", "returned")}  # fmt: skip
            settled = [o["settled"] for o in over if o["settled"] is not None]
            epochs = total["epochs"]
            rows.append({
                "group": g.variant.label, "preference": pref, "threshold": threshold,
                "final_value": iqm_ci(final_value),
                "met": int((final_value <= threshold * (1 + m.tolerance)).sum()), "n": g.n,
                "final_lambda": iqm_ci(sc.scores(g, sc.column_window(f"lambda/{pref}"))),
                "agree": sum(c[0] for c in counts), "total": sum(c[1] for c in counts),
                "returned": total["returned"], "within": total["within"], "epochs": epochs,
                "within_share": total["within"] / max(epochs, 1),
                "settled": float(np.median(settled)) if settled else None,
                "settled_runs": len(settled), "engaged": total["engaged"],
                "active_share": total["active"] / max(epochs, 1),
                "same_as": None if same_as == g.variant.label else same_as,
            })  # fmt: skip
    counted = [r for r in rows if r["same_as"] is None]
    pooled = {k: sum(r[k] for r in counted) for k in ("met", "agree", "total")}
    return {"tolerance": m.tolerance, "rows": rows, **pooled,
            "pairs": sum(r["n"] for r in counted)}  # fmt: skip


def measure_lambda_gaps(m: cl.LambdaGaps, ctx: Context) -> dict[str, Any]:
    """lambda_a - lambda_b over the first and last 10%; how each changes from its first 10% to
    its last (``b_fall``: first minus last of b; ``a_rise``: last minus first of a)."""
    group = ctx.of(m.group)

    def window(pref: str, last: bool) -> np.ndarray:
        return sc.scores(group, sc.column_window(f"lambda/{pref}", last=last))

    found: dict[str, Any] = {
        "a": m.a, "b": m.b,
        "early": bootstrap_ci(window(m.a, False) - window(m.b, False)),
        "late": bootstrap_ci(window(m.a, True) - window(m.b, True)),
        "b_fall": bootstrap_ci(window(m.b, False) - window(m.b, True)),
        "a_rise": bootstrap_ci(window(m.a, True) - window(m.a, False)),
    }  # fmt: skip
    curves = [r.metrics.set_index("env_steps")[f"lambda/{m.a}"] for r in group.runs.values()]
    if not curves:
        return found | {"peak": None, "peak_step": None, "last_step": None, "end": None}
    mean = np.mean(np.vstack([c.to_numpy(dtype=np.float64) for c in curves]), axis=0)
    steps, peak = curves[0].index.to_numpy(), int(np.argmax(mean))
    return found | {"peak": float(mean[peak]), "peak_step": int(steps[peak]),
                    "last_step": int(steps[-1]), "end": float(np.mean(window(m.a, True))),
                    "b_end": float(np.mean(window(m.b, True)))}  # fmt: skip


def measure_lambda_weight(m: cl.LambdaWeight, ctx: Context) -> dict[str, Any]:
    """Per preference: the epoch where the seed mean of lambda * d is largest against the
    entropy term entropy_coef * H (``loss/entropy`` is H), both terms there, and that epoch's
    share of training."""
    runs = [r.metrics[r.metrics["env_steps"] > 0] for r in ctx.of(m.group).runs.values()]
    out = {}
    for pref in m.prefs:
        out[pref] = {"ratio": math.nan, "term": math.nan, "entropy": math.nan, "epoch": None}
        if not runs or any("loss/entropy" not in r for r in runs):
            continue
        term = np.mean([(r[f"lambda/{pref}"] * r[f"violation/{pref}"]).to_numpy() for r in runs], 0)
        entropy = m.entropy_coef * np.mean([r["loss/entropy"].to_numpy() for r in runs], 0)
        ratio = term / entropy
        if np.isnan(ratio).all():
            continue
        top = int(np.nanargmax(ratio))
        out[pref] = {"ratio": float(ratio[top]), "term": float(term[top]),
                     "entropy": float(entropy[top]), "epoch": int(runs[0]["epoch"].iloc[top]),
                     "lambda": float(np.mean([r[f"lambda/{pref}"].max() for r in runs])),
                     "at": (top + 1) / len(ratio)}  # fmt: skip
    return {"entropy_coef": m.entropy_coef, "prefs": out}


def measure_aside(m: cl.Aside, ctx: Context) -> dict[str, Any]:
    """Comparisons on another env, each side named with its env; pending on their own."""
    short = pending([ctx.of(g) for g in cl.groups_in(m.rows)])
    if short:
        return {"pending": short, "rows": []}

    def named(row: cl.Compare) -> cl.Compare:
        y = f"{ctx.of(row.y).variant.label}, {row.y.env}" if row.y else ""
        x = f"{ctx.of(row.x).variant.label}, {row.x.env}"
        return dataclasses.replace(row, x_name=row.x_name or x, y_name=row.y_name or y)

    return {"pending": [], "rows": [measure_compare(named(row), ctx) for row in m.rows]}


@functools.cache
def _entropy_bound(overrides: tuple[str, ...]) -> tuple[float, int] | None:
    """Compose the config as mpac.train would (a tenth of a second; once per report)."""
    from mpac.config import compose_config  # Hydra: only where a bound is asked for

    return entropy_bound(compose_config([*overrides, "run_dir=report-check"]))


def measure_entropy_bound(m: cl.EntropyBound, ctx: Context) -> dict[str, Any]:
    """Per env of the artefact: the entropy threshold against log |A| of the env's actions."""
    sweep = ctx.plan.sweeps[m.artefact]
    scale, variant, envs = sweep.reproduce_at, sweep.variant(m.variant), {}
    for env in sweep.envs:
        demos = PLACEHOLDER_DEMOS if variant.needs_demos else None
        cell = Cell(env, variant, sweep.seeds[scale][0])
        found = _entropy_bound(tuple(train_overrides(cell, scale, ctx.plan.budget(env, scale),
                                                     demos)))  # fmt: skip
        if found is not None:
            threshold, actions = found
            bound = math.log(actions)
            envs[env] = {"threshold": threshold, "actions": actions, "bound": bound,
                         "binds": threshold < bound}  # fmt: skip
    return {"envs": envs, "unbound": [e for e, b in envs.items() if not b["binds"]]}


def measure_largest_lambda(m: cl.LargestLambda, ctx: Context) -> dict[str, Any]:
    groups = [ctx.of(g) for g in m.groups]
    peaks = [float(r.metrics[f"lambda/{m.pref}"].max()) for g in groups for r in g.runs.values()]
    return {"value": max(peaks, default=math.nan), "left_zero": sum(p > 0 for p in peaks),
            "runs": len(peaks), "labels": [g.variant.label for g in groups]}  # fmt: skip


def expert_summary(results: Path, env: str, scale: str) -> dict | None:
    run, _ = read_run(results / scale / "experts" / env, seed=0)
    return run.summary if run else None


def measure_expert(m: cl.ExpertBeside, ctx: Context) -> dict[str, Any] | None:
    s = expert_summary(ctx.results, m.env, ctx.scale(m.artefact))
    if s is None:
        return None
    against = iqm_ci(ctx.of(m.group).final_scores()).mean
    return {"score": float(s["final_score"]), "std": float(s["final_score_std"]),
            "episodes": s["budget"]["eval_episodes"], "against": against,
            "better": s["final_score"] > against}  # fmt: skip


def budget_share(plan: Plan, artefact: str) -> dict[str, Any]:
    """An artefact's training steps at its reproduction scale, as a share of the paper's."""
    sweep = plan.sweeps[artefact]
    mine, theirs = sweep.budgets[sweep.reproduce_at], sweep.budgets["paper"]
    steps = mine["epochs"] * mine["steps_per_epoch"]
    share = steps / (theirs["epochs"] * theirs["steps_per_epoch"])
    return {"share": share, "scale": sweep.reproduce_at}


def measure_published(m: cl.PublishedTally, ctx: Context) -> dict[str, Any]:
    rows = []
    for _, row in ctx.published.iterrows():
        a2c, ppo = row["mpac_paper_a2c"], row["mpac_paper_ppo"]
        best, best_by = (a2c, "A2C") if float(a2c) >= float(ppo) else (ppo, "PPO")
        rows.append({"game": row["game"], "mpac": str(row["mpac_paper_mpac"]), "best": str(best),
                     "best_by": best_by,
                     "rel": float(row["mpac_paper_mpac"]) / float(best) - 1})  # fmt: skip
    higher = sum(r["rel"] > 0 for r in rows)
    closest = max((r for r in rows if r["rel"] <= 0), key=lambda r: r["rel"], default=None)
    tie = (f"{closest['game']} ({closest['mpac']} against {closest['best_by']}'s "
           f"{closest['best']})" if closest else "none")  # fmt: skip
    return {"rows": rows, "higher": higher, "lower": len(rows) - higher, "tie": tie}


MEASURES: dict[type, Callable[[Any, Context], Any]] = {
    cl.Compare: measure_compare,
    cl.Compares: lambda m, ctx: [measure_compare(row, ctx) for row in m.rows],
    cl.EachEnv: lambda m, ctx: [measure_compare(each_env(m, e), ctx)
                             for e in ctx.plan.sweeps[m.artefact].envs],  # fmt: skip
    cl.Constraints: measure_constraints,
    cl.LambdaGaps: measure_lambda_gaps,
    cl.LambdaWeight: measure_lambda_weight,
    cl.Aside: measure_aside,
    cl.EntropyBound: measure_entropy_bound,
    cl.LargestLambda: measure_largest_lambda,
    cl.ExpertBeside: measure_expert,
    cl.PublishedTally: measure_published,
}


def groups_read(m: Any, ctx: Context) -> list[cl.Group]:
    """The groups a measure reads that make its claim pending (an Aside waits on its own)."""
    if isinstance(m, cl.EachEnv):
        return cl.groups_in(tuple(each_env(m, env) for env in ctx.plan.sweeps[m.artefact].envs))
    return [] if isinstance(m, cl.Aside) else cl.groups_in(m)


# --- checks: rows in a state of the scale -------------------------------------------------------


def row(label: str, state: str, reason: str, effect: Estimate | None = None, **more: Any) -> dict:
    """One checked statement: what it is about, its state, why in a word, its effect and
    ``norm`` (the effect on a scale shared by every row of the summary figure)."""
    effect = {} if effect is None else {"effect": dataclasses.asdict(effect)}
    return {"label": label, "state": state, "reason": reason, **more, **effect}


def normalised(e: Estimate, unit: float, margin: float | None = None) -> dict[str, Any] | None:
    if not unit or math.isnan(unit) or not e.has_interval:
        return None
    return {"mean": e.mean / unit, "low": e.low / unit, "high": e.high / unit,
            "margin": None if margin is None else margin / unit}  # fmt: skip


def compared_row(c: sc.Compared, weight: dict[str, Any] | None = None) -> dict[str, Any]:
    """A superiority test as a row: paired where the groups share seeds. ``weight``: the
    LambdaWeight fact of the preferences compared (none of which acted: inconclusive)."""
    label, pr = f"{c.comparison.x} vs {c.comparison.y}", c.paired
    if pr is None:  # unpaired: rliable's P(X > Y) decides
        state = {BETTER: REPRODUCED, WORSE: CONTRADICTED}.get(c.relation, INCONCLUSIVE)
        return row(label, state, c.relation, c.comparison.poi, score=c.comparison.score,
                   test="P(X > Y)", relation=c.relation)  # fmt: skip
    unit = pr.margin / sc.MARGIN_SHARE if pr.margin else math.nan
    common = {"score": c.comparison.score, "test": "median paired difference", "p": pr.p,
              "relation": c.relation, "same": pr.same, "margin": pr.margin,
              "norm": normalised(pr.diff, unit, pr.margin),
              "weak": c.relation in (BETTER, WORSE) and pr.p > 0.05}  # fmt: skip
    if c.relation == IDENTICAL:
        return row(label, INCONCLUSIVE, "identical curves: the preference never acted",
                   pr.diff, **common)  # fmt: skip
    acted = weight is None or any(w["ratio"] >= cl.MIN_WEIGHT for w in weight["prefs"].values())
    if not acted:
        return row(label, INCONCLUSIVE, "the preference never acted", pr.diff, **common)
    if c.relation == BETTER:
        return row(label, REPRODUCED, "better", pr.diff, **common)
    if c.relation == WORSE:
        return row(label, CONTRADICTED, "worse", pr.diff, **common)
    if pr.diff.has_interval and pr.diff.high < pr.margin:
        return row(label, CONTRADICTED, "no gain as large as the margin", pr.diff, **common)
    return row(label, INCONCLUSIVE, "interval too wide to rule a gain out", pr.diff, **common)


def check_faster(c: cl.Faster, facts: dict, ctx: Context) -> list[dict]:
    out = []
    for key, weight in zip(c.facts, c.acted or ("",) * len(c.facts), strict=True):
        found = facts[key]
        rows = found["rows"] if isinstance(found, dict) else [found]  # an Aside holds a list
        out += [compared_row(r, facts[weight] if weight else None) for r in rows]
    return out


def check_not_worse(c: cl.NotWorse, facts: dict, ctx: Context) -> list[dict]:
    out = []
    for found in facts[c.fact]:
        pr, label = found.paired, f"{found.comparison.x} vs {found.comparison.y}"
        if pr is None or found.relation == IDENTICAL:
            reason = "identical curves" if pr is not None else "unpaired"
            out.append(row(label, INCONCLUSIVE, reason, pr.diff if pr else None))
            continue
        state, reason = (REPRODUCED, "within the margin") if pr.non_inferior else (
            (CONTRADICTED, "worse by more than the margin") if pr.diff.high < -pr.margin
            else (INCONCLUSIVE, "interval too wide"))  # fmt: skip
        unit = pr.margin / sc.MARGIN_SHARE
        out.append(row(label, state, reason, pr.diff, p=pr.p, margin=pr.margin,
                       score=found.comparison.score, test="median paired difference",
                       norm=normalised(pr.diff, unit, -pr.margin)))  # fmt: skip
    return out


def under_control(r: dict[str, Any]) -> bool:
    """The constraint settled within threshold and is met at the end, in a majority of runs."""
    return 2 * r["settled_runs"] > r["n"] and 2 * r["met"] > r["n"]


def constraint_row(r: dict[str, Any], tolerance: float) -> dict[str, Any]:
    label, v = f"{r['group']}: {r['preference']}", r["final_value"]
    limit = r["threshold"] * (1 + tolerance)
    transient = {k: r[k] for k in ("within_share", "settled", "settled_runs", "met", "n",
                                   "threshold", "same_as")}  # fmt: skip
    norm = normalised(Estimate(limit - v.mean, limit - v.high, limit - v.low, v.n), r["threshold"])
    if under_control(r):
        return row(label, REPRODUCED, "settles and is met at the end", v, norm=norm, **transient)
    if v.has_interval and v.low > limit:
        return row(label, CONTRADICTED, "violated at the end", v, norm=norm, **transient)
    return row(label, INCONCLUSIVE, "not settled in most runs", v, norm=norm, **transient)


def check_respected(c: cl.Respected, facts: dict, ctx: Context) -> list[dict]:
    found = facts[c.fact]
    return [constraint_row(r, found["tolerance"]) for r in found["rows"] if not r["same_as"]]


def check_under_control(c: cl.UnderControl, facts: dict, ctx: Context) -> list[dict]:
    found = facts[c.fact]
    return [constraint_row(r, found["tolerance"]) for r in found["rows"]
            if r["preference"] in c.prefs]  # fmt: skip


def check_follows(c: cl.Follows, facts: dict, ctx: Context) -> list[dict]:
    distinct = [r for r in facts[c.fact]["rows"] if not r["same_as"]]
    rows = [r for r in distinct if r["engaged"]]
    idle = [f"{r['group']}: {r['preference']}" for r in distinct if not r["engaged"]]
    if not rows:
        return [row("every multiplier", INCONCLUSIVE, "no multiplier engaged", idle=idle)]
    hits, total = sum(r["agree"] for r in rows), sum(r["total"] for r in rows)
    low = min((r for r in rows if r["total"]), key=lambda r: r["agree"] / r["total"], default=None)
    lowest = None if low is None else {"cell": f"{low['group']}: {low['preference']}",
                                       "agree": low["agree"], "total": low["total"]}  # fmt: skip
    share = hits / max(total, 1)
    state = REPRODUCED if share >= cl.MIN_SHARE else CONTRADICTED
    return [row("the multipliers that engaged", state, f"{share:.1%} of epochs in play",
                hits=hits, total=total, share=share, idle=idle, lowest=lowest)]  # fmt: skip


def check_early_gain(c: cl.EarlyGain, facts: dict, ctx: Context) -> list[dict]:
    early, late = facts[c.early], facts[c.late]
    first = compared_row(early)
    if early.paired is not None and late.paired is not None:
        g_early, g_late = early.paired.diff.mean, late.paired.diff.mean
    else:  # unpaired: the IQM gaps
        g_early = early.comparison.x_iqm.mean - early.comparison.y_iqm.mean
        g_late = late.comparison.x_iqm.mean - late.comparison.y_iqm.mean
    if first["state"] == REPRODUCED and not g_early > g_late:
        first.update(state=CONTRADICTED, reason="the gain early is not larger than late")
    return [first | {"gap_early": g_early, "gap_late": g_late}]


def lambda_name(pref: str) -> str:
    return {"gail": "lambda_GAIL", "reference": "lambda_reference"}.get(pref, f"lambda_{pref}")


def interval_row(label: str, e: Estimate, unit: float | None, why: tuple[str, str]) -> dict:
    """Above 0 reproduces, below 0 contradicts, an interval that holds 0 is inconclusive."""
    norm = normalised(e, unit) if unit else None
    if e.has_interval and e.low > 0:
        return row(label, REPRODUCED, why[0], e, norm=norm)
    if e.has_interval and e.high < 0:
        return row(label, CONTRADICTED, why[1], e, norm=norm)
    return row(label, INCONCLUSIVE, "interval holds 0", e, norm=norm)


def check_ends_above(c: cl.EndsAbove, facts: dict, ctx: Context) -> list[dict]:
    g = facts[c.fact]
    label = f"{lambda_name(g['a'])} - {lambda_name(g['b'])}, last 10%"
    return [interval_row(label, g["late"], abs(g.get("b_end") or 0), ("ends above", "ends below"))]


def check_climbs(c: cl.Climbs, facts: dict, ctx: Context) -> list[dict]:
    g = facts[c.fact]
    label = f"{lambda_name(g['a'])}, last 10% - first 10%"
    return [interval_row(label, g["a_rise"], abs(g.get("peak") or 0), ("climbs", "falls"))]


def check_used_early(c: cl.UsedEarly, facts: dict, ctx: Context) -> list[dict]:
    g, w = facts[c.fact], facts[c.weight]["prefs"][facts[c.fact]["b"]]
    label = f"{lambda_name(g['b'])} - {lambda_name(g['a'])}, first 10%"
    gap = g["early"]
    above = Estimate(-gap.mean, -gap.high, -gap.low, gap.n)  # b above a: -(a - b)
    found = interval_row(label, above, None, ("above", "below"))
    found |= {"peak_epoch": w["epoch"], "peak_at": w.get("at"), "peak_ratio": w["ratio"]}
    if found["state"] == REPRODUCED and not (w.get("at") or 1) <= cl.EARLY:
        found.update(state=CONTRADICTED, reason="its weight peaks later")
    return [found]


def check_used_throughout(c: cl.UsedThroughout, facts: dict, ctx: Context) -> list[dict]:
    rows = [r for r in facts[c.fact]["rows"] if r["preference"] == c.pref]
    share = rows[0]["active_share"] if rows else math.nan
    label = f"{lambda_name(c.pref)} above 0"
    if share >= cl.MIN_SHARE:
        return [row(label, REPRODUCED, "throughout", share=share)]
    if facts[c.weight]["prefs"][c.pref]["ratio"] < cl.MIN_WEIGHT:
        return [row(label, INCONCLUSIVE, "the preference never acted", share=share)]
    return [row(label, CONTRADICTED, "not throughout", share=share)]


def check_controls(c: cl.Controls, facts: dict, ctx: Context) -> list[dict]:
    w = facts[c.weight]["prefs"][c.pref]
    rows = [r for r in facts[c.constraints]["rows"] if r["preference"] == c.pref]
    label = f"{lambda_name(c.pref)}: lambda * d / entropy term, and its constraint"
    more = {"ratio": w["ratio"], "epoch": w["epoch"], "term": w["term"], "entropy": w["entropy"],
            "settles": bool(rows) and all(map(under_control, rows))}  # fmt: skip
    if not w["ratio"] >= cl.MIN_WEIGHT:
        return [row(label, INCONCLUSIVE, "the preference never acted", **more)]
    state = REPRODUCED if more["settles"] else CONTRADICTED
    return [row(label, state, "controls" if more["settles"] else "does not settle", **more)]


def check_stays_zero(c: cl.StaysZero, facts: dict, ctx: Context) -> list[dict]:
    found = facts[c.fact]
    state = REPRODUCED if found["value"] == 0.0 else CONTRADICTED
    return [row(f"largest lambda in {found['runs']} runs", state,
                "never left 0" if state == REPRODUCED else f"left 0 in {found['left_zero']} runs",
                largest=found["value"], left_zero=found["left_zero"])]  # fmt: skip


def check_at_scale(c: cl.AtScale, facts: dict, ctx: Context) -> list[dict]:
    scale = ctx.scale(c.artefact)
    state = REPRODUCED if scale == c.scale else NOT_TESTED
    return [row(f"{c.artefact} at the paper's budget", state, f"{scale} scale", scale=scale)]


def check_ale_tally(c: cl.AleTally, facts: dict, ctx: Context) -> list[dict]:
    """M-PAC on each game against our A2C (rerun, compared paired) and PPO (quoted, against the
    interval of M-PAC's mean): it beats them when better than both, loses when worse than
    either, and ties otherwise."""
    outcomes = []
    for env, a2c in zip(ctx.plan.sweeps[c.artefact].envs, facts[c.fact], strict=True):
        mpac = bootstrap_ci(ctx.of(cl.Group(c.artefact, c.variant, env)).final_scores())
        ppo = float(ctx.published.loc[env, "mpac_paper_ppo"])
        outcomes.append("loses" if a2c.relation == WORSE or mpac.high < ppo else
                        "beats" if a2c.relation == BETTER and mpac.low > ppo else "ties")
    expected = dict(c.expected)
    tally = {o: outcomes.count(o) for o in expected}
    state = REPRODUCED if tally == expected else CONTRADICTED
    reason = "as the paper" if state == REPRODUCED else "not as the paper"
    return [row("games beaten, tied, lost", state, reason, found=tally, expected=expected,
                games=outcomes)]  # fmt: skip


CHECKS: dict[type, Callable[[Any, dict, Context], list[dict]]] = {
    cl.Faster: check_faster, cl.NotWorse: check_not_worse, cl.Respected: check_respected,
    cl.Follows: check_follows, cl.EarlyGain: check_early_gain, cl.EndsAbove: check_ends_above,
    cl.Climbs: check_climbs, cl.UsedEarly: check_used_early, cl.Controls: check_controls,
    cl.UsedThroughout: check_used_throughout, cl.UnderControl: check_under_control,
    cl.StaysZero: check_stays_zero, cl.AtScale: check_at_scale, cl.AleTally: check_ale_tally,
}  # fmt: skip


# --- a claim ------------------------------------------------------------------------------------


def combine(states: list[str]) -> str:
    """Every state reproduced: reproduced; some: partly; else contradicted if any is, else
    inconclusive (not tested when nothing was)."""
    tested = [s for s in states if s != NOT_TESTED]
    if not tested:
        return NOT_TESTED
    if all(s == REPRODUCED for s in tested):
        return REPRODUCED
    if any(s in (REPRODUCED, PARTLY) for s in tested):
        return PARTLY
    return CONTRADICTED if CONTRADICTED in tested else INCONCLUSIVE


def pending(groups: list[RunSet]) -> list[dict[str, Any]]:
    """The groups with fewer than MIN_SEEDS finished runs."""
    return [{"env": g.env, "variant": g.variant.id, "n": g.n, "seeds": len(g.seeds)}
            for g in groups if g.n < sc.MIN_SEEDS]  # fmt: skip


def judge(check: Any, facts: dict, ctx: Context) -> dict[str, Any]:
    rows = CHECKS[type(check)](check, facts, ctx)
    return {"kind": type(check).__name__, "state": combine([r["state"] for r in rows]),
            "rows": rows}  # fmt: skip


def claim_groups(claim: cl.Claim, ctx: Context) -> list[RunSet]:
    """The groups a claim's facts read that make it pending, each once."""
    read = dict.fromkeys(g for m in claim.facts.values() for g in groups_read(m, ctx))
    return [ctx.of(g) for g in read]


def compute(claim: cl.Claim, ctx: Context) -> cl.ClaimResult:
    """Measure what the claim reads, then decide: pending, a failed gate, or its parts."""
    facts = {k: MEASURES[type(m)](m, ctx) for k, m in claim.facts.items()}
    result = cl.ClaimResult(claim.number, claim.title, PENDING, facts)
    result.pending = pending(claim_groups(claim, ctx))
    if result.pending:
        return result
    for i, gate in enumerate(claim.gates):
        if judge(gate, facts, ctx)["state"] != REPRODUCED:
            result.verdict, result.gate = NOT_TESTED, i
            return result
    for part in claim.parts:
        checks = [judge(c, facts, ctx) for c in part.checks]
        result.parts.append({"quote": part.quote, "where": part.where, "test": part.test,
                             "ours": part.ours, "checks": checks,
                             "state": combine([c["state"] for c in checks])})  # fmt: skip
    result.verdict = combine([p["state"] for p in result.parts if not p["ours"]])
    mark_repeats(result)
    result.caveats = [judge(c, facts, ctx) for c in claim.caveats]
    return result


def mark_repeats(result: cl.ClaimResult) -> None:
    """A comparison whose numbers are an earlier row's (arms identical seed for seed) names that
    row instead of repeating them."""
    seen: dict[tuple, str] = {}
    for r in (r for p in result.parts for c in p["checks"] for r in c["rows"] if "test" in r):
        first = seen.setdefault((r.get("score"), *r["effect"].values()), r["label"])
        if first != r["label"]:
            r["repeats"] = first


def deciding_rows(result: cl.ClaimResult) -> list[dict[str, Any]]:
    return [r for p in result.parts if not p["ours"] for c in p["checks"] for r in c["rows"]]


def finish(result: cl.ClaimResult, claim: cl.Claim, ctx: Context) -> cl.ClaimResult:
    """The confidence of a decided verdict: high at the paper's budget on 10 seeds, medium on
    5, low below the paper's budget; a level lower for each failing caveat and weak evidence."""
    if result.verdict in (PENDING, NOT_TESTED):
        return result
    share = budget_share(ctx.plan, claim.artefact)["share"]
    seeds = min((g.n for g in claim_groups(claim, ctx)), default=0)
    lowered = sum(c["state"] != REPRODUCED for c in result.caveats)
    lowered += any(r.get("weak") for r in deciding_rows(result))
    result.confidence = confidence(share, seeds, lowered)
    return result


def confidence(share: float, seeds: int, lowered: int) -> str:
    base = 2 if share >= 1 and seeds >= 10 else 1 if share >= 1 else 0
    return LEVELS[max(0, base - lowered)]


def compute_all(ctx: Context) -> list[cl.ClaimResult]:
    return [finish(compute(claim, ctx), claim, ctx) for claim in cl.CLAIMS]


def headline(result: cl.ClaimResult) -> list[dict[str, Any]]:
    """The rows the first screen shows: the first that holds and the first that does not."""
    rows = [r for r in deciding_rows(result) if "effect" in r]
    held = [r for r in rows if r["state"] == REPRODUCED and "test" in r][:1]  # a comparison
    failed = [r for r in rows if r["state"] != REPRODUCED][:1]
    return held + failed


def to_json(value: Any) -> Any:
    """A result as JSON: dataclasses as objects (a comparison with its relation), NaN as null."""
    if isinstance(value, sc.Compared):
        pr = value.paired
        paired_json = None if pr is None else to_json(pr) | {
            "relation": pr.relation, "identical": pr.identical, "non_inferior": pr.non_inferior}
        return {**to_json(value.comparison), "n": list(value.n), "paired": paired_json,
                "primary_relation": value.relation}  # fmt: skip
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return fields | {"relation": value.relation} if isinstance(value, sc.Comparison) else fields
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_json(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, np.generic):
        return to_json(value.item())
    return value


def claims_json(results: list[cl.ClaimResult], ctx: Context) -> list[dict[str, Any]]:
    """What ``claims.json`` holds: each result, with what the first screen states beside it."""
    out = []
    for result, claim in zip(results, cl.CLAIMS, strict=True):
        envs = ctx.plan.sweeps[claim.artefact].envs
        out.append(to_json(result) | {
            "tested": claim.tested, "figures": list(claim.figures),
            "env": ", ".join(envs) if len(envs) < 3 else f"{len(envs)} Atari games",
            "budget": budget_share(ctx.plan, claim.artefact),
            "seeds": min((g.n for g in claim_groups(claim, ctx)), default=0),
            "headline": to_json(headline(result)), "rule_change": claim.rule_change})  # fmt: skip
    return out


def peer_checks(ctx: Context) -> list[dict[str, Any]]:
    """Our A2C against SB3's per peer sweep: each score per env (two implementations: other
    initial weights, so unpaired), and whether each learned (final against step 0, paired)."""
    from mpac.plan.cost import env_info
    from mpac.plan.sweeps import describe_budget
    from mpac.report.stats import false_positive_rate

    out = []
    for artefact in (a for a in ("peer_pendulum", "peer_atari") if a in ctx.plan.sweeps):
        sweep, envs = ctx.plan.sweeps[artefact], []
        for env in sweep.envs:
            ours, peer = (ctx.of(cl.Group(artefact, v, env)) for v in ("a2c", "sb3-a2c"))
            short = pending([ours, peer])
            if short:  # as a claim does: no comparison on fewer than MIN_SEEDS seeds a side
                envs.append({"env": env, "pending": short})
                continue
            against = []
            for score in (sc.final_score, sc.area("last10"), sc.area("all")):
                c = sc.compare(ours, peer, score, f"ours, {env}", f"SB3, {env}")
                against.append(compared_row(sc.Compared(c, (ours.n, peer.n)))
                               | {"x_iqm": c.x_iqm, "y_iqm": c.y_iqm})  # fmt: skip
            learned = [compared_row(sc.learned(g, who)) | {"who": who, "floor": 2 / 2**g.n}
                       for g, who in ((ours, "ours"), (peer, "SB3"))]  # fmt: skip
            envs.append({"env": env, "pending": [], "against": against, "learned": learned,
                         "precision": [g.config_value("precision") for g in (ours, peer)],
                         "error_rate": false_positive_rate("poi", min(ours.n, peer.n)),
                         "n": min(ours.n, peer.n)})  # fmt: skip
        # the runs' own count, else the env config's (the budget is said before runs land)
        a2c = num_envs(ctx.of(cl.Group(artefact, "a2c", e)) for e in sweep.envs)
        out.append({"artefact": artefact, "title": sweep.title, "scale": sweep.reproduce_at,
                    "budget": describe_budget(sweep.budgets[sweep.reproduce_at],
                                              a2c or env_info(sweep.envs[0])[1]),
                    "envs": envs})  # fmt: skip
    return out
