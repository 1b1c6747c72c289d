"""The reproduction report, ``paper/REPRODUCTION.md``: each claim of the paper against our runs.

``python -m mpac.report reproduction --out paper/REPRODUCTION.md`` (the workflow's ``report``
target) reads the committed runs of every sweep at its ``reproduce_at`` scale, draws the figures
beside the report, and checks the six claims declared in :mod:`mpac.report.claims` one by one.
This module is the compute step: each measure and each part type of a claim has one function here
(:data:`MEASURES`, :data:`RULES`), and :func:`compute` gives a :class:`ClaimResult`, which
:mod:`mpac.report.render` turns into Markdown and :func:`make_report` also writes as
``reproduction/claims.json``. A verdict follows from numbers printed next to it:

- where two groups share seeds (variants of one seed share initial weights and env seeds), they
  are compared paired: X is better (worse) when the bootstrap interval of the median per-seed
  difference is above (below) 0, with a Wilcoxon signed-rank p beside it; *not worse* is
  non-inferiority against a margin of 5% of the observed range; arms whose evaluation curves
  are equal seed for seed are named *identical* and not compared (:mod:`.scores`);
- otherwise two groups differ only when the bootstrap interval of rliable's probability of
  improvement excludes 1/2; the unpaired IQMs and P(X > Y) are shown beside the paired test;
- a constraint is judged over all of training: the share of epochs within its threshold, the
  first epoch after which it stays met, and whether its multiplier engaged (rose above 0 while
  violated); a part about a multiplier that never engaged is *untestable under this reading*;
- a claim needs at least :data:`MIN_SEEDS` finished seeds in every group it reads; with fewer
  it is *pending* and names what is missing;
- a claim about learning is *not testable at this scale* when the runs it reads did not learn
  measurably at the budget they were run at (final against step-0 evaluations), or when it is
  about a budget that was not run (its gates).

Beside the claims it sets the verdicts before the rerun (issue 15) against these
(:mod:`.moved`) and reads the fp32 against bf16 evidence of issue 14 (:mod:`.precision`).

The robustness study (:func:`study`, its section of the report and
``reproduction/robustness.json``) computes the claims again under each alternative reading of
:mod:`mpac.report.readings`, with the same rules, and says which verdicts a reading flips.

The report holds no timestamp, so a rebuild from the same runs gives the same file.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mpac.plan.check import PLACEHOLDER_DEMOS, entropy_bound
from mpac.plan.cost import env_info
from mpac.plan.sweeps import (
    FIGURE_KINDS,
    REPRODUCTION,
    Cell,
    Plan,
    SweepError,
    describe_budget,
    load_sweeps,
    train_overrides,
)
from mpac.report import moved, precision, render
from mpac.report.claims import (
    CLAIMS,
    MIN_SEEDS,
    NOT_SUPPORTED,
    NOT_TESTABLE,
    PENDING,
    SUPPORTED,
    UNTESTABLE,
    AleTally,
    Aside,
    AtScale,
    BudgetShare,
    Claim,
    ClaimResult,
    Compare,
    Compared,
    Compares,
    Constraints,
    Controls,
    EachEnv,
    EarlyGain,
    EndsAbove,
    Engaged,
    EntropyBound,
    Expect,
    ExpertBeside,
    Group,
    HeldThroughout,
    LambdaFollows,
    LambdaGaps,
    LambdaWeight,
    LargestLambda,
    NotWorse,
    PartResult,
    PublishedTally,
    StartsAbove,
    StaysZero,
    UsedThroughout,
)
from mpac.report.figures import curves_figure, lambdas_figure, save_png, study_figure
from mpac.report.readings import (
    BASE_ENV,
    CLAIM2_BY_CLAIM6,
    NOT_ROBUST,
    NOT_RUN,
    READINGS,
    ROBUST,
    STUDY,
    UNDECIDED,
    UNTESTED,
    Reading,
    Study,
    StudyCell,
    StudyRow,
    decisive,
    groups_in,
    swap_groups,
)
from mpac.report.render import fmt
from mpac.report.runs import RunSet, collect, expected_of, left_out_notes, load_run
from mpac.report.scores import (
    BETTER,
    IDENTICAL,
    WORSE,
    Comparison,
    Score,
    area,
    column_window,
    compare,
    final_score,
    learned,
    paired,
    paired_learned,
    pairs_enough,
    scores,
)
from mpac.report.stats import Estimate, bootstrap_ci, false_positive_rate, iqm_ci
from mpac.report.table import build_table1, load_published, to_markdown


@dataclass
class Context:
    """Every sweep's runs at its reproduction scale (or every sweep's at the scale ``at``), and
    the paper's published Table 1."""

    plan: Plan
    results: Path
    runsets: dict[str, dict[tuple[str, str], RunSet]]
    published: Any = None
    sweeps: Path = Path("sweeps")
    at: str = REPRODUCTION
    identities: bool = True  # every run read was checked against its expected identity

    def group(self, artefact: str, env: str, variant: str) -> RunSet:
        return self.runsets[artefact][(env, variant)]

    def of(self, g: Group) -> RunSet:
        return self.group(g.artefact, g.env, g.variant)

    def scale(self, artefact: str) -> str:
        return self.plan.scale_of(artefact, self.at)


def load_context(
    results: str | Path = "results",
    sweeps: str | Path = "sweeps",
    published: str | Path | None = "paper/published_table1.csv",
    scale: str = REPRODUCTION,
) -> Context:
    """The runs of every sweep at ``scale`` (by default each at its ``reproduce_at``: the
    report's; another scale is for the robustness table made at that scale). Without
    ``published``, the claims that quote the paper's Table 1 (claim 5) cannot be computed."""
    plan = load_sweeps(sweeps)
    scales = {name: plan.scale_of(name, scale) for name in plan.sweeps}
    runsets = {}
    for name, sweep in plan.sweeps.items():
        at = scales[name]
        runsets[name] = {
            (env, v.id): collect(results, at, env, v, sweep.seeds[at], sweep.budgets[at],
                                 expected_of(plan, results, at, env, v))  # fmt: skip
            for env in sweep.envs
            for v in sweep.variants
        }
    table = None if published is None else load_published(published)
    return Context(plan, Path(results), runsets, table, Path(sweeps), scale)


def score_of(name: str) -> Score:
    """A score by its name in :data:`SCORE_TEXT` (``final_score``, ``area_<part>``)."""
    return final_score if name == "final_score" else area(name.removeprefix("area_"))


# --- measures: one function per measure type of mpac.report.claims -----------------------------


def compared(x: RunSet, y: RunSet, score: Score, x_name: str = "", y_name: str = "") -> Compared:
    """X against Y, unpaired (rliable's) and, where they share MIN_SEEDS seeds, paired."""
    c = compare(x, y, score, x_name, y_name)
    pair = paired(x, y, score, c) if pairs_enough(x, y) else None
    return Compared(c, (x.n, y.n), pair)


def measure_compare(m: Compare, ctx: Context) -> Compared:
    x = ctx.of(m.x)
    if m.y is None:  # final against step-0 evaluations of the same runs: paired by run
        return Compared(learned(x, m.x_name), (x.n, x.n), paired_learned(x) if x.n else None)
    return compared(x, ctx.of(m.y), score_of(m.score), m.x_name, m.y_name)


def measure_compares(m: Compares, ctx: Context) -> list[Compared]:
    return [measure_compare(row, ctx) for row in m.rows]


def each_env(m: EachEnv, env: str) -> Compare:
    y = None if m.y is None else Group(m.artefact, m.y, env)
    return Compare(
        Group(m.artefact, m.x, env), y, m.score, m.x_name.format(env=env), m.y_name.format(env=env)
    )


def measure_each_env(m: EachEnv, ctx: Context) -> list[Compared]:
    return [measure_compare(each_env(m, env), ctx) for env in ctx.plan.sweeps[m.artefact].envs]


def lambda_follows_violation(run, pref: str) -> tuple[int, int]:
    """(agreeing epochs, epochs with a violation off its threshold).

    Projected gradient ascent raises lambda while the epoch's mean constraint value exceeds the
    threshold and lowers it (to no less than 0) while it is below.
    """
    m = run.metrics
    lam = m[f"lambda/{pref}"].to_numpy(dtype=np.float64)
    value = m[f"violation/{pref}"].to_numpy(dtype=np.float64)
    threshold = m[f"threshold/{pref}"].to_numpy(dtype=np.float64)
    agree = total = 0
    for t in range(1, len(m)):
        if np.isnan(value[t]) or value[t] == threshold[t]:
            continue
        if value[t] < threshold[t] and lam[t] == 0.0 and lam[t - 1] == 0.0:
            continue  # an idle multiplier: agreeing here says nothing about the rule
        delta = lam[t] - lam[t - 1]
        total += 1
        if value[t] > threshold[t]:
            agree += delta > 0
        else:
            agree += delta < 0 or lam[t] == 0.0
    return agree, total


def constraint_over_training(run, pref: str, tolerance: float) -> dict[str, Any]:
    """One run's constraint over all of training: epochs within threshold * (1 + tolerance),
    the first epoch after which it stays within, whether lambda engaged (rose above 0 in an
    epoch whose constraint was violated), and the epochs with lambda above 0."""
    m = run.metrics[run.metrics["env_steps"] > 0]
    lam_all = run.metrics[f"lambda/{pref}"].to_numpy(dtype=np.float64)
    lam = m[f"lambda/{pref}"].to_numpy(dtype=np.float64)
    value = m[f"violation/{pref}"].to_numpy(dtype=np.float64)
    threshold = m[f"threshold/{pref}"].to_numpy(dtype=np.float64)
    epochs = m["epoch"].to_numpy()
    within = value <= threshold * (1 + tolerance)
    outside = np.flatnonzero(~within)
    if not len(outside):
        settled = int(epochs[0]) if len(epochs) else None
    elif outside[-1] + 1 < len(epochs):
        settled = int(epochs[outside[-1] + 1])
    else:
        settled = None  # still outside at the end
    rose = np.diff(lam_all)[-len(lam) :] > 0 if len(lam) else np.array([], dtype=bool)
    return {
        "within": int(within.sum()),
        "epochs": len(within),
        "settled": settled,
        "engaged": bool(np.any(rose & (lam > 0) & (value > threshold))),
        "active": int((lam > 0).sum()),
    }


def iqm_or_nan(values: np.ndarray) -> Estimate:
    values = values[~np.isnan(values)]
    return iqm_ci(values) if len(values) else Estimate(math.nan, math.nan, math.nan, 0)


def _constraint_fingerprint(g: Any, pref: str) -> tuple:
    """What a row's numbers are made of, seed for seed: two groups with the same fingerprint are
    one set of runs (an arm whose other multipliers never moved), so the pooled counts take it
    once."""
    cols = [f"lambda/{pref}", f"violation/{pref}"]
    return (
        pref,
        tuple((s, r.metrics[cols].to_numpy().tobytes()) for s, r in sorted(g.runs.items())),
    )


def measure_constraints(m: Constraints, ctx: Context) -> dict[str, Any]:
    rows = []
    seen: dict[tuple, str] = {}
    for g in map(ctx.of, m.groups):
        if not g.n:
            continue
        for pref in (p for p in g.variant.preferences if not m.prefs or p in m.prefs):
            fingerprint = _constraint_fingerprint(g, pref)
            same_as = seen.setdefault(fingerprint, g.variant.label)
            final_value = scores(g, column_window(f"violation/{pref}"))
            threshold = float(next(iter(g.runs.values())).metrics[f"threshold/{pref}"].iloc[0])
            counts = [lambda_follows_violation(r, pref) for r in g.runs.values()]
            returned = 0
            for r in g.runs.values():
                lam = r.metrics[f"lambda/{pref}"].to_numpy()
                first = np.flatnonzero(lam > 0)
                returned += bool(len(first) and (lam[first[0] :] == 0).any())
            over = [constraint_over_training(r, pref, m.tolerance) for r in g.runs.values()]
            settled = [o["settled"] for o in over if o["settled"] is not None]
            epochs = sum(o["epochs"] for o in over)
            rows.append(
                {
                    "group": g.variant.label,
                    "preference": pref,
                    "threshold": threshold,
                    "final_value": iqm_or_nan(final_value),
                    "met": int((final_value <= threshold * (1 + m.tolerance)).sum()),
                    "n": g.n,
                    "final_lambda": iqm_or_nan(scores(g, column_window(f"lambda/{pref}"))),
                    "agree": sum(c[0] for c in counts),
                    "total": sum(c[1] for c in counts),
                    "returned": returned,
                    "within": sum(o["within"] for o in over),
                    "epochs": epochs,
                    "within_share": sum(o["within"] for o in over) / max(epochs, 1),
                    # median over the runs that settle; how many settle
                    "settled": float(np.median(settled)) if settled else None,
                    "settled_runs": len(settled),
                    "engaged": sum(o["engaged"] for o in over),
                    "active_share": sum(o["active"] for o in over) / max(epochs, 1),
                    # the group whose runs these are, seed for seed, when another row has them
                    "same_as": None if same_as == g.variant.label else same_as,
                }
            )
    counted = [r for r in rows if r["same_as"] is None]
    return {
        "tolerance": m.tolerance,
        "rows": rows,
        "met": sum(r["met"] for r in counted),
        "pairs": sum(r["n"] for r in counted),
        "agree": sum(r["agree"] for r in counted),
        "total": sum(r["total"] for r in counted),
    }


def measure_lambda_gaps(m: LambdaGaps, ctx: Context) -> dict[str, Any]:
    """lambda_a - lambda_b over the first and last 10%, and where lambda_a's seed mean peaks."""
    group = ctx.of(m.group)

    def gap(last: bool) -> Estimate:
        a = scores(group, column_window(f"lambda/{m.a}", last=last))
        return bootstrap_ci(a - scores(group, column_window(f"lambda/{m.b}", last=last)))

    found: dict[str, Any] = {"a": m.a, "b": m.b, "early": gap(False), "late": gap(True)}
    # lambda_b over the first 10% minus over the last 10%, run by run: is b used most early?
    b_first = scores(group, column_window(f"lambda/{m.b}", last=False))
    found["b_fall"] = bootstrap_ci(b_first - scores(group, column_window(f"lambda/{m.b}")))
    curves = [r.metrics.set_index("env_steps")[f"lambda/{m.a}"] for r in group.runs.values()]
    if not curves:
        return found | {"peak": None, "peak_step": None, "last_step": None, "end": None}
    mean = np.mean(np.vstack([c.to_numpy(dtype=np.float64) for c in curves]), axis=0)
    steps = curves[0].index.to_numpy()
    peak = int(np.argmax(mean))
    return found | {
        "peak": float(mean[peak]),
        "peak_step": int(steps[peak]),
        "last_step": int(steps[-1]),
        "end": float(np.mean(scores(group, column_window(f"lambda/{m.a}")))),
    }


def measure_lambda_weight(m: LambdaWeight, ctx: Context) -> dict[str, Any]:
    """Per preference: the epoch where the seed mean of lambda * d is largest against the entropy
    term entropy_coef * H (``loss/entropy`` is H), with both terms there."""
    group = ctx.of(m.group)
    runs = [r.metrics[r.metrics["env_steps"] > 0] for r in group.runs.values()]
    out = {}
    nothing = {"ratio": math.nan, "term": math.nan, "entropy": math.nan, "epoch": None}
    for pref in m.prefs:
        if not runs or any("loss/entropy" not in r for r in runs):
            out[pref] = nothing
            continue
        term = np.mean([(r[f"lambda/{pref}"] * r[f"violation/{pref}"]).to_numpy() for r in runs], 0)
        entropy = m.entropy_coef * np.mean([r["loss/entropy"].to_numpy() for r in runs], 0)
        ratio = term / entropy
        if np.isnan(ratio).all():
            out[pref] = nothing
            continue
        top = int(np.nanargmax(ratio))
        out[pref] = {
            "ratio": float(ratio[top]),
            "term": float(term[top]),
            "entropy": float(entropy[top]),
            "epoch": int(runs[0]["epoch"].iloc[top]),
            "lambda": float(np.mean([r[f"lambda/{pref}"].max() for r in runs])),
        }
    return {"entropy_coef": m.entropy_coef, "prefs": out}


def measure_aside(m: Aside, ctx: Context) -> dict[str, Any]:
    """Comparisons beside the verdict: pending on their own while a group is short of seeds.
    Each side is named with its env, so that the table cannot be read as the claim's own."""
    groups = list(dict.fromkeys(g for row in m.rows for g in (row.x, row.y) if g is not None))
    short = pending([ctx.of(g) for g in groups])
    if short:
        return {"pending": short, "rows": []}

    def named(row: Compare) -> Compare:
        x_name = row.x_name or f"{ctx.of(row.x).variant.label}, {row.x.env}"
        y_name = row.y_name or (f"{ctx.of(row.y).variant.label}, {row.y.env}" if row.y else "")
        return dataclasses.replace(row, x_name=x_name, y_name=y_name)

    return {"pending": [], "rows": [measure_compare(named(row), ctx) for row in m.rows]}


@functools.cache
def _entropy_bound(overrides: tuple[str, ...]) -> tuple[float, int] | None:
    """Compose the config as mpac.train would (a tenth of a second; once per report)."""
    from mpac.config import compose_config  # Hydra: only where a bound is asked for

    return entropy_bound(compose_config([*overrides, "run_dir=report-check"]))


def measure_entropy_bound(m: EntropyBound, ctx: Context) -> dict[str, Any]:
    """Per env of the artefact: the entropy threshold against log |A| of the env's actions."""
    sweep = ctx.plan.sweeps[m.artefact]
    scale = sweep.reproduce_at
    variant = sweep.variant(m.variant)
    envs = {}
    for env in sweep.envs:
        demos = PLACEHOLDER_DEMOS if variant.needs_demos else None
        cell = Cell(env, variant, sweep.seeds[scale][0])
        found = _entropy_bound(
            tuple(train_overrides(cell, scale, ctx.plan.budget(env, scale), demos))
        )
        if found is None:
            continue
        threshold, actions = found
        bound = math.log(actions)
        envs[env] = {
            "threshold": threshold,
            "actions": actions,
            "bound": bound,
            "binds": threshold < bound,
        }
    return {"envs": envs, "unbound": [e for e, b in envs.items() if not b["binds"]]}


def measure_largest_lambda(m: LargestLambda, ctx: Context) -> dict[str, Any]:
    groups = [ctx.of(g) for g in m.groups]
    peaks = [float(r.metrics[f"lambda/{m.pref}"].max()) for g in groups for r in g.runs.values()]
    return {
        "value": max(peaks, default=math.nan),
        "left_zero": sum(peak > 0 for peak in peaks),  # runs whose multiplier ever left 0
        "runs": len(peaks),
        "labels": [g.variant.label for g in groups],
    }


def expert_summary(ctx: Context, env: str, scale: str) -> dict | None:
    run = load_run(ctx.results / scale / "experts" / env, seed=0)
    return run.summary if run else None


def measure_expert(m: ExpertBeside, ctx: Context) -> dict[str, Any] | None:
    s = expert_summary(ctx, m.env, ctx.scale(m.artefact))
    if s is None:
        return None
    against = iqm_ci(ctx.of(m.group).final_scores()).mean
    return {
        "score": float(s["final_score"]),
        "std": float(s["final_score_std"]),
        "episodes": s["budget"]["eval_episodes"],
        "against": against,
        "better": s["final_score"] > against,
    }


def measure_budget(m: BudgetShare, ctx: Context) -> dict[str, Any]:
    sweep = ctx.plan.sweeps[m.artefact]
    scale = sweep.reproduce_at
    mine, theirs = sweep.budgets[scale], sweep.budgets["paper"]
    share = (mine["epochs"] * mine["steps_per_epoch"]) / (
        theirs["epochs"] * theirs["steps_per_epoch"]
    )
    return {"share": share, "scale": scale}


def measure_published(m: PublishedTally, ctx: Context) -> dict[str, Any]:
    rows = []
    for _, row in ctx.published.iterrows():
        a2c, ppo = row["mpac_paper_a2c"], row["mpac_paper_ppo"]
        best, best_by = (a2c, "A2C") if float(a2c) >= float(ppo) else (ppo, "PPO")
        # the published strings as printed, so the table shows the paper's digits
        rows.append(
            {
                "game": row["game"],
                "mpac": str(row["mpac_paper_mpac"]),
                "best": str(best),
                "best_by": best_by,
                "rel": float(row["mpac_paper_mpac"]) / float(best) - 1,
            }
        )
    higher = sum(r["rel"] > 0 for r in rows)
    lower = [r for r in rows if r["rel"] <= 0]
    closest = max(lower, key=lambda r: r["rel"]) if lower else None
    tie = (
        f"{closest['game']} ({closest['mpac']} against {closest['best_by']}'s {closest['best']})"
        if closest
        else "none"
    )
    return {"rows": rows, "higher": higher, "lower": len(rows) - higher, "tie": tie}


MEASURES: dict[type, Callable[[Any, Context], Any]] = {
    Compare: measure_compare,
    Compares: measure_compares,
    EachEnv: measure_each_env,
    Constraints: measure_constraints,
    LambdaGaps: measure_lambda_gaps,
    LambdaWeight: measure_lambda_weight,
    Aside: measure_aside,
    EntropyBound: measure_entropy_bound,
    LargestLambda: measure_largest_lambda,
    ExpertBeside: measure_expert,
    BudgetShare: measure_budget,
    PublishedTally: measure_published,
}


def groups_read(m: Any, ctx: Context) -> list[Group]:
    """The groups a measure reads, in order (for what a pending claim waits on)."""
    if isinstance(m, Compare):
        return [m.x] + ([m.y] if m.y else [])
    if isinstance(m, Compares):
        return [g for row in m.rows for g in groups_read(row, ctx)]
    if isinstance(m, EachEnv):
        envs = ctx.plan.sweeps[m.artefact].envs
        return [g for env in envs for g in groups_read(each_env(m, env), ctx)]
    if isinstance(m, Constraints | LargestLambda):
        return list(m.groups)
    if isinstance(m, LambdaGaps | ExpertBeside | LambdaWeight):
        return [m.group]
    return []


# --- rules: one function per part type of mpac.report.claims -----------------------------------


def _part(part: Any, holds: bool, untestable: bool = False, **values: Any) -> PartResult:
    fields = {f.name: getattr(part, f.name) for f in dataclasses.fields(part)}
    text = part.text.format(**{**fields, **values.pop("names", {})})
    return PartResult(type(part).__name__, text, bool(holds), values, bool(untestable))


def rule_expect(p: Expect, facts: dict[str, Any], ctx: Context) -> PartResult:
    """Superiority (or the named relation), paired where the groups share seeds; identical arms
    are untestable, not compared."""
    c = facts[p.fact]
    untestable = c.relation == IDENTICAL
    holds = c.relation == p.relation and not untestable
    return _part(p, holds, untestable, comparison=c, names={"x": c.comparison.x})


def rule_not_worse(p: NotWorse, facts: dict[str, Any], ctx: Context) -> PartResult:
    """Non-inferiority: each paired interval's low end above minus its margin."""
    rows = facts[p.fact]
    compared_rows = [c for c in rows if c.relation != IDENTICAL]
    failing = [c for c in compared_rows if c.paired is None or not c.paired.non_inferior]
    holds = bool(compared_rows) and not failing
    names = [c.comparison.x for c in failing]
    return _part(p, holds, not compared_rows, comparisons=rows, failing=names)


def rule_held_throughout(p: HeldThroughout, facts: dict[str, Any], ctx: Context) -> PartResult:
    rows = facts[p.fact]["rows"]
    short = [r for r in rows if r["within_share"] < p.min_share]
    return _part(p, bool(rows) and not short, rows=rows, short=short)


def rule_lambda_follows(p: LambdaFollows, facts: dict[str, Any], ctx: Context) -> PartResult:
    # a row that repeats another's runs seed for seed is counted once
    distinct = [r for r in facts[p.fact]["rows"] if not r.get("same_as")]
    rows = [r for r in distinct if r["engaged"]]
    idle = [f"{r['group']} / {r['preference']}" for r in distinct if not r["engaged"]]
    hits, total = sum(r["agree"] for r in rows), sum(r["total"] for r in rows)
    share = hits / max(total, 1)
    # the cell that agrees least, shown beside the pooled share (where lambda sits near 0, the
    # projection at 0 makes it rise in epochs whose mean is below the threshold)
    counted = [r for r in rows if r["total"]]
    low = min(counted, key=lambda r: r["agree"] / r["total"], default=None)
    lowest = (
        {
            "cell": f"{low['group']} / {low['preference']}",
            "agree": low["agree"],
            "total": low["total"],
        }
        if low
        else None
    )
    return _part(
        p,
        bool(rows) and share >= p.min_share,
        not rows,
        hits=hits,
        total=total,
        share=share,
        idle=idle,
        lowest=lowest,
    )


def _rows_of(found: dict[str, Any], pref: str) -> list[dict[str, Any]]:
    return [r for r in found["rows"] if r["preference"] == pref]


def rule_used_throughout(p: UsedThroughout, facts: dict[str, Any], ctx: Context) -> PartResult:
    rows = _rows_of(facts[p.fact], p.pref)
    share = rows[0]["active_share"] if rows else math.nan
    return _part(p, share >= p.min_share, pref=p.pref, share=share)


def _under_control(row: dict[str, Any]) -> bool:
    """A majority of the row's runs engaged their multiplier and settled within threshold."""
    return 2 * min(row["engaged"], row["settled_runs"]) > row["n"]


def rule_controls(p: Controls, facts: dict[str, Any], ctx: Context) -> PartResult:
    w = facts[p.fact]["prefs"][p.pref]
    rows = _rows_of(facts[p.constraints], p.pref)
    settles = bool(rows) and all(map(_under_control, rows))
    return _part(p, w["ratio"] >= p.min_weight and settles, weight=w, rows=rows, settles=settles)


def rule_engaged(p: Engaged, facts: dict[str, Any], ctx: Context) -> PartResult:
    """Every named constraint: engaged and settled (met up to the end) in a majority of runs."""
    rows = [r for pref in p.prefs for r in _rows_of(facts[p.fact], pref)]
    off = [r for r in rows if not _under_control(r)]
    return _part(p, bool(rows) and not off, rows=rows, off=[r["preference"] for r in off])


def rule_starts_above(p: StartsAbove, facts: dict[str, Any], ctx: Context) -> PartResult:
    """lambda_b above lambda_a over the first 10%, and b used most near the beginning: its own
    first 10% above its last 10% (both CIs over seeds)."""
    g = facts[p.fact]
    early, fall = g["early"], g["b_fall"]
    above = early.has_interval and early.high < 0
    return _part(p, above and fall.has_interval and fall.low > 0, gaps=g)


def gap(c: Comparison) -> float:
    """How much X's IQM exceeds Y's."""
    return c.x_iqm.mean - c.y_iqm.mean


def rule_early_gain(p: EarlyGain, facts: dict[str, Any], ctx: Context) -> PartResult:
    """X better early (the primary test), and by more early than late: the median paired
    differences where both windows are paired, else the IQM gaps."""
    early, late = facts[p.early], facts[p.late]
    both_paired = early.paired is not None and late.paired is not None
    if both_paired:
        g_early, g_late = early.paired.diff.mean, late.paired.diff.mean
    else:
        g_early, g_late = gap(early.comparison), gap(late.comparison)
    holds = early.relation == BETTER and g_early > g_late
    return _part(
        p, holds, early=early, late=late, gap_early=g_early, gap_late=g_late, paired=both_paired
    )


def rule_ends_above(p: EndsAbove, facts: dict[str, Any], ctx: Context) -> PartResult:
    g = facts[p.fact]
    early, late = g["early"], g["late"]
    holds = late.has_interval and late.low > 0 and early.mean <= late.mean
    return _part(p, holds, gaps=g)


def rule_stays_zero(p: StaysZero, facts: dict[str, Any], ctx: Context) -> PartResult:
    found = facts[p.fact]
    largest = found["value"]
    return _part(
        p, largest == 0.0, largest=largest, left_zero=found["left_zero"], runs=found["runs"]
    )


def rule_at_scale(p: AtScale, facts: dict[str, Any], ctx: Context) -> PartResult:
    scale = ctx.scale(p.artefact)
    return _part(p, scale == p.scale, artefact=p.artefact, scale=scale)


def ale_outcome(against_a2c: Compared | Comparison, mpac_mean: Estimate, ppo: float) -> str:
    """M-PAC on one game against both baselines: our A2C (rerun, compared paired where the seeds
    are shared, else by P(X > Y); identical arms tie) and PPO
    (quoted, so compared with the interval of M-PAC's mean score). It beats them when it is
    better than both, loses when it is worse than either, and ties otherwise."""
    if against_a2c.relation == WORSE or mpac_mean.high < ppo:
        return "loses"
    if against_a2c.relation == BETTER and mpac_mean.low > ppo:
        return "beats"
    return "ties"


def rule_ale_tally(p: AleTally, facts: dict[str, Any], ctx: Context) -> PartResult:
    games = facts[p.fact]  # M-PAC against our A2C, one comparison per env of the artefact
    outcomes = []
    for env, row in zip(ctx.plan.sweeps[p.artefact].envs, games, strict=True):
        mpac_mean = bootstrap_ci(ctx.group(p.artefact, env, p.variant).final_scores())
        ppo = float(ctx.published.loc[env, "mpac_paper_ppo"])
        outcomes.append(ale_outcome(row, mpac_mean, ppo))
    expected = dict(p.expected)
    found = {o: outcomes.count(o) for o in expected}
    return _part(p, found == expected, id=p.id, found=found, expected=expected, games=outcomes)


RULES: dict[type, Callable[[Any, dict[str, Any], Context], PartResult]] = {
    Expect: rule_expect,
    NotWorse: rule_not_worse,
    HeldThroughout: rule_held_throughout,
    LambdaFollows: rule_lambda_follows,
    UsedThroughout: rule_used_throughout,
    Controls: rule_controls,
    Engaged: rule_engaged,
    StartsAbove: rule_starts_above,
    EarlyGain: rule_early_gain,
    EndsAbove: rule_ends_above,
    StaysZero: rule_stays_zero,
    AtScale: rule_at_scale,
    AleTally: rule_ale_tally,
}


# --- a claim ------------------------------------------------------------------------------------


def pending(groups: list[RunSet]) -> list[dict[str, Any]]:
    """The groups with fewer than MIN_SEEDS finished runs (each group once)."""
    return [
        {"env": g.env, "variant": g.variant.id, "n": g.n, "seeds": len(g.seeds)}
        for g in groups
        if g.n < MIN_SEEDS
    ]


def compute(claim: Claim, ctx: Context) -> ClaimResult:
    """Measure what the claim reads, then decide: pending, a failed gate, or its parts."""
    facts = {k: MEASURES[type(m)](m, ctx) for k, m in claim.facts.items()}
    result = ClaimResult(claim.number, claim.statement, claim.artefacts, PENDING, facts)
    read = list(dict.fromkeys(g for m in claim.facts.values() for g in groups_read(m, ctx)))
    result.pending = pending([ctx.of(g) for g in read])
    if result.pending:
        return result
    for i, gate in enumerate(claim.gates):
        if not RULES[type(gate.rule)](gate.rule, facts, ctx).holds:
            result.verdict, result.gate = NOT_TESTABLE, i
            return result
    result.parts = [RULES[type(p)](p, facts, ctx) for p in claim.parts]
    result.verdict = verdict(result.parts)
    return result


def verdict(parts: list[PartResult]) -> str:
    """Supported when every part holds; not supported when a testable part fails; untestable
    under this reading when the only parts that fail have nothing to test."""
    if all(p.holds for p in parts):
        return SUPPORTED
    if any(not p.holds and not p.untestable for p in parts):
        return NOT_SUPPORTED
    return UNTESTABLE


def compute_all(ctx: Context) -> list[ClaimResult]:
    return [compute(claim, ctx) for claim in CLAIMS]


def to_json(value: Any) -> Any:
    """A result as JSON: dataclasses as objects (a comparison with its relation), NaN as null."""
    if isinstance(value, Compared):
        paired_json = None
        if value.paired is not None:
            pr = value.paired
            paired_json = to_json(pr) | {
                "relation": pr.relation,
                "identical": pr.identical,
                "non_inferior": pr.non_inferior,
            }
        return {
            **to_json(value.comparison),
            "n": list(value.n),
            "paired": paired_json,
            "primary_relation": value.relation,
        }
    if isinstance(value, Comparison):
        fields = {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return fields | {"relation": value.relation}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_json(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, np.generic):
        return to_json(value.item())
    return value


# --- the robustness study: each claim re-evaluated under each reading of mpac.report.readings ---
#
# A claim's verdict is computed again, by the same rules (compute), on the claim with the
# reading's groups substituted for the baseline's (substituted), on the study's seeds (those of
# sweeps/robustness.yaml: 0-4) for every group. Only the facts its parts and gates name are kept
# (readings.decisive): the evidence printed beside a claim does not decide it, and a reading need
# not rerun the groups only that evidence reads. Each claim's baseline is computed twice: on every
# seed of its sweeps (the report's verdict) and on the study's seeds (what a reading is set
# against, seed for seed; where the two agree, five seeds suffice for that claim). A reading
# *flips* a claim when its verdict differs from the baseline's on the same seeds; a claim is
# *robust* when no reading flips it, *pending* while a cell it needs waits for runs.


def substituted(claim: Claim, reading: Reading) -> Claim:
    """The claim as ``reading`` reads it: its decisive facts, with the reading's groups."""
    return swap_groups(decisive(claim), reading.substitute)


def uncovered(claim: Claim, reading: Reading, plan: Plan) -> list[Group]:
    """The groups the claim's verdict reads that the reading changes but neither runs nor keeps
    (declared): a claim the reading re-evaluates must have none."""
    runs, kept = dict(reading.runs), dict(reading.kept)
    return [
        g
        for g in groups_in(decisive(claim).facts)
        if g.env == BASE_ENV
        and g.variant not in runs
        and g.variant not in kept
        and reading.changes(plan.variant(g.variant))
    ]


# --- seeds ---------------------------------------------------------------------------------------


def on_seeds(ctx: Context, seeds: tuple[int, ...]) -> Context:
    """The context with every group narrowed to ``seeds``: readings and baseline alike, so that
    every comparison is made on the same seeds."""
    keep = set(seeds)

    def narrowed(rs: RunSet) -> RunSet:
        return RunSet(
            rs.env,
            rs.variant,
            tuple(s for s in rs.seeds if s in keep),
            {s: r for s, r in rs.runs.items() if s in keep},
            {s: why for s, why in rs.stale.items() if s in keep},
        )

    runsets = {
        a: {k: narrowed(rs) for k, rs in groups.items()} for a, groups in ctx.runsets.items()
    }
    return dataclasses.replace(ctx, runsets=runsets)


# --- the study -----------------------------------------------------------------------------------


def deciding(result: ClaimResult, reference: ClaimResult | None = None) -> list[int]:
    """The parts (indices) that decide the verdict: those that fail when it is not supported,
    the untestable ones when it is untestable, and when it is supported those that fail in
    ``reference`` (what made it hold)."""
    parts = result.parts
    if result.verdict == NOT_SUPPORTED:
        return [i for i, p in enumerate(parts) if not p.holds and not p.untestable]
    if result.verdict == UNTESTABLE:
        return [i for i, p in enumerate(parts) if p.untestable]
    if result.verdict == SUPPORTED and reference is not None and reference.parts:
        return [i for i, p in enumerate(reference.parts) if not p.holds]
    return []


def decided(verdict: str) -> bool:
    return verdict not in (PENDING, NOT_RUN)


def study_cell(claim: Claim, reading: Reading, ctx: Context, baseline: ClaimResult) -> StudyCell:
    """One claim under one reading, against its baseline on the same seeds."""
    artefacts = {g.artefact for _, g in reading.runs}
    if claim.number not in reading.claims or not artefacts <= set(ctx.plan.sweeps):
        return StudyCell(reading.id, NOT_RUN, None, None, [])
    swapped = substituted(claim, reading)
    result = compute(swapped, ctx)
    idle = unlearned_a2c(swapped, reading, ctx) if result.parts else {}
    if idle:
        result = against_unlearned(swapped, result, idle, ctx)
    flips = flipped(result.verdict, baseline.verdict)
    return StudyCell(
        reading.id, result.verdict, flips, result, deciding(result, baseline), list(idle.values())
    )


def unlearned_a2c(claim: Claim, reading: Reading, ctx: Context) -> dict[Group, dict[str, Any]]:
    """The A2C groups that ``reading`` reruns and ``claim`` reads which did not learn: their
    final evaluations not above their step-0 ones (paired by run)."""
    rerun = {g for _, g in reading.runs}
    out = {}
    for g in dict.fromkeys(groups_in(claim.facts)):
        rs = ctx.of(g)
        if g not in rerun or rs.variant.algo != "a2c" or rs.n < MIN_SEEDS:
            continue
        gain = paired_learned(rs)
        if gain.relation != BETTER:
            out[g] = {"group": rs.variant.label, "gain": gain.diff}
    return out


def part_facts(claim: Claim, part: Any) -> list[str]:
    """The facts (measure names) a part of ``claim`` reads."""
    fields = (getattr(part, f.name) for f in dataclasses.fields(part))
    return [v for v in fields if isinstance(v, str) and v in claim.facts]


def against_unlearned(
    claim: Claim, result: ClaimResult, idle: dict[Group, dict[str, Any]], ctx: Context
) -> ClaimResult:
    """The result with each part that reads an A2C that learned nothing made untestable ("faster
    than an A2C that learned nothing" tests nothing); the other parts, and so a failure that
    does not rest on A2C, stand. The verdict follows from the parts again."""
    parts = []
    for spec, found in zip(claim.parts, result.parts, strict=True):
        read = {g for k in part_facts(claim, spec) for g in groups_read(claim.facts[k], ctx)}
        hit = [idle[g] for g in read if g in idle]
        if hit:
            values = {**found.values, "unlearned": hit}
            found = dataclasses.replace(found, holds=False, untestable=True, values=values)
        parts.append(found)
    return dataclasses.replace(result, parts=parts, verdict=verdict(parts))


TESTED = (SUPPORTED, NOT_SUPPORTED)  # the verdicts that test a claim


def flipped(verdict: str, baseline: str) -> bool | None:
    """Whether the claim is supported under one of the two and not supported under the other.
    None unless both tested it: pending, untestable or not testable is no test, so no flip."""
    if verdict not in TESTED or baseline not in TESTED:
        return None
    return verdict != baseline


def part_states(result: ClaimResult) -> list[tuple[bool, bool]]:
    return [(p.holds, p.untestable) for p in result.parts]


def seeds_suffice(baseline: ClaimResult, on: ClaimResult) -> bool | None:
    """Whether the study's seeds reproduce the baseline: the same verdict, and every part in the
    same state (a verdict can agree while a part that a reading is meant to move does not)."""
    if not decided(baseline.verdict) or not decided(on.verdict):
        return None
    return on.verdict == baseline.verdict and part_states(on) == part_states(baseline)


def robustness_of(baseline: ClaimResult, cells: list[StudyCell]) -> str:
    """Not robust when a reading flips whether it is supported; pending while its baseline or a
    cell it needs waits for runs; untested when no reading tested it; robust otherwise."""
    if any(c.flips for c in cells):
        return NOT_ROBUST
    if not decided(baseline.verdict) or any(c.verdict == PENDING for c in cells):
        return PENDING
    if not any(c.flips is not None for c in cells):
        return UNTESTED
    return ROBUST


def part_texts(claim: Claim, results: list[ClaimResult]) -> list[str]:
    """What each part of the claim says: from a result that has its parts, else the templates."""
    for r in results:
        if r.parts:
            return [p.text for p in r.parts]
    return [template_text(p) for p in claim.parts]


class _KeepUnknown(dict):
    def __missing__(self, key: str) -> str:
        return "{" + key + "}"


def template_text(part: Any) -> str:
    """A part's text before any run is read: its own fields filled in (``{min_share:.0%}`` as
    90%), the names only a result knows left as they are."""
    fields = {f.name: getattr(part, f.name) for f in dataclasses.fields(part)}
    try:
        return part.text.format_map(_KeepUnknown(fields))
    except (ValueError, AttributeError, KeyError, IndexError):  # a spec on an unknown name
        return part.text


def study(
    ctx: Context,
    baselines: dict[int, ClaimResult] | None = None,
    seeds: tuple[int, ...] | None = None,
    readings: tuple[Reading, ...] = READINGS,
) -> Study | None:
    """Every claim some reading re-evaluates, under every reading; None without the study's
    sweep. ``baselines``: the report's results (on every seed), if already computed."""
    if STUDY not in ctx.plan.sweeps:
        return None
    sweep = ctx.plan.sweeps[STUDY]
    runs_of = sweep.seeds[ctx.plan.scale_of(STUDY, ctx.at)]
    seeds = tuple(seeds or runs_of)
    if not set(seeds) <= set(runs_of):  # a reading's groups have no other runs than these
        raise SweepError(
            f"the robustness study runs seeds {_seed_range(tuple(runs_of))} "
            f"({sweep.path}); seeds {_seed_range(seeds)} ask for runs it does not make"
        )
    narrow = on_seeds(ctx, seeds)
    numbers = sorted({n for r in readings for n in r.claims})
    rows = []
    for claim in (c for c in CLAIMS if c.number in numbers):
        baseline = (baselines or {}).get(claim.number) or compute(claim, ctx)
        on = compute(decisive(claim), narrow)
        cells = [study_cell(claim, r, narrow, on) for r in readings]
        failed = decided(baseline.verdict) and baseline.verdict != SUPPORTED
        suffice = seeds_suffice(baseline, on)
        robust, why = robustness_of(on, cells), ""
        holds_under = [c.reading for c in cells if failed and c.verdict == SUPPORTED and c.flips]
        if suffice is False:  # a flip against five seeds that are not the baseline says nothing
            robust, holds_under = UNDECIDED, []
            why = f"seeds {_seed_range(seeds)} do not reproduce the baseline part by part"
        rows.append(
            StudyRow(
                claim.number,
                claim.statement,
                part_texts(claim, [baseline, on, *(c.result for c in cells if c.result)]),
                baseline,
                on,
                deciding(baseline),
                deciding(on),
                cells,
                robust,
                holds_under,
                suffice,
                why,
                sum(c.flips is not None for c in cells),
            )
        )
    described = [reading_json(r) for r in readings]
    for reading, shown in zip(readings, described, strict=True):
        if reading.scope == CLAIM2_BY_CLAIM6:
            shown["scope_holds"] = claim6_part_holds(rows, reading.id)
    untested = [d["label"] for d in described if d.get("scope_holds")]
    for row in rows:  # claim 2 is left out by readings whose argument their own runs undo
        if row.claim == 2 and untested:
            if row.robust in (ROBUST, UNTESTED):
                row.robust = UNDECIDED
            left_out = "left out by " + ", ".join(untested) + ", where claim 6's part holds"
            row.why = "; ".join(w for w in (row.why, left_out) if w)
    return Study(seeds, described, rows)


def _seed_range(seeds: tuple[int, ...]) -> str:
    s = sorted(seeds)
    return f"{s[0]}-{s[-1]}" if s == list(range(s[0], s[-1] + 1)) else ", ".join(map(str, s))


def claim6_part_holds(rows: list[StudyRow], reading: str) -> bool | None:
    """Whether claim 6's "lambda_GAIL ends above lambda_reference" part holds under ``reading``
    (None while undecided): a reading that leaves claim 2 out rests on that part failing."""
    for row in rows:
        if row.claim != 6:
            continue
        for cell in row.cells:
            if cell.reading == reading and cell.result is not None:
                if cell.result.verdict == PENDING:
                    return None
                ends = [p for p in cell.result.parts if p.kind == "EndsAbove"]
                return ends[0].holds if ends else None
    return None


def reading_json(r: Reading) -> dict[str, Any]:
    """A reading as the study file and the renderer see it."""
    return {
        "id": r.id,
        "label": r.label,
        "change": r.change,
        "why": r.why,
        "overrides": list(r.overrides),
        "claims": list(r.claims),
        "runs": {v: dataclasses.asdict(g) for v, g in r.runs},
        "kept": dict(r.kept),
        "scope": r.scope,
    }


# --- peer check and run inventory --------------------------------------------------------------


def peer_checks(ctx: Context) -> list[dict[str, Any]]:
    """Our A2C against SB3's, per peer sweep: each score per env, and whether each learned."""
    out = []
    for artefact in ("peer_pendulum", "peer_atari"):
        if artefact not in ctx.plan.sweeps:
            continue
        sweep = ctx.plan.sweeps[artefact]
        envs = []
        # the runs' own count, else the env config's (the budget is said before runs land)
        num_envs = next(
            (n for env in sweep.envs if (n := ctx.group(artefact, env, "a2c").num_envs())),
            env_info(sweep.envs[0])[1],
        )
        for env in sweep.envs:
            ours, peer = ctx.group(artefact, env, "a2c"), ctx.group(artefact, env, "sb3-a2c")
            short = pending([ours, peer])
            if short:  # as a claim does: no comparison on fewer than MIN_SEEDS seeds a side
                envs.append({"env": env, "pending": short, "against": [], "learned": []})
                continue
            # two implementations: different initial weights, so compared unpaired
            against = [
                Compared(
                    compare(ours, peer, score, f"ours, {env}", f"SB3, {env}"), (ours.n, peer.n)
                )
                for score in (final_score, area("last10"), area("all"))
            ]
            # a check is only as sharp as the learning it compares: did either learn at all?
            # Final against step-0 evaluations of the same runs, paired by run (as the claims')
            checks = [
                Compared(learned(g, f"{who}, {env}"), (g.n, g.n), paired_learned(g))
                for g, who in ((ours, "ours"), (peer, "SB3"))
            ]
            # the unpaired rule's real error rate at these seeds (nominal 5%)
            error_rate = false_positive_rate("poi", min(ours.n, peer.n))
            envs.append({"env": env, "pending": [], "against": against, "learned": checks,
                         "precision": (ours.precision(), peer.precision()),
                         "error_rate": error_rate})  # fmt: skip
        out.append(
            {
                "artefact": artefact,
                "title": sweep.title,
                "scale": sweep.reproduce_at,
                "budget": describe_budget(sweep.budgets[sweep.reproduce_at], num_envs),
                "envs": envs,
            }
        )
    return out


def inventory(ctx: Context) -> str:
    lines = [
        "| artefact | scale | budget | finished runs | left out |",
        "|---|---|---|---:|---|",
    ]
    for name, sweep in ctx.plan.sweeps.items():
        groups = list(ctx.runsets[name].values())
        done = sum(g.n for g in groups)
        wanted = sum(len(g.seeds) for g in groups)
        notes = "; ".join(left_out_notes(groups)) or "none"
        budget = describe_budget(sweep.budgets[sweep.reproduce_at])
        lines.append(f"| {name} | {sweep.reproduce_at} | {budget} | {done} of {wanted} | {notes} |")
    return "\n".join(lines)


def largest_lambdas(ctx: Context, env: str = "pendulum") -> str:
    """The largest multiplier each preference reached in any M-PAC run on ``env`` at the
    paper's lambda learning rate (a reading that changes it is left out), and where."""
    largest: dict[str, tuple[float, str]] = {}
    for groups in ctx.runsets.values():
        for (group_env, _), g in groups.items():
            faster = any(o.startswith("algo.lambda_lr=") for o in g.variant.overrides)
            if group_env != env or faster:
                continue
            for r in g.runs.values():
                for pref in g.variant.preferences:
                    value = float(r.metrics[f"lambda/{pref}"].max())
                    if value > largest.get(pref, (-math.inf, ""))[0]:
                        largest[pref] = (value, f"{g.variant.label}, seed {r.seed}")
    return (
        ", ".join(f"{k} {fmt(v)} ({where})" for k, (v, where) in sorted(largest.items()))
        or "no runs yet"
    )


def experts(ctx: Context) -> str:
    """Each expert behind the demonstrations: env, scale and its final evaluation score."""
    found = []
    for path in sorted(ctx.results.glob("*/experts/*/summary.json")):
        s = expert_summary(ctx, path.parent.name, path.parent.parent.parent.name)
        if s is None:
            continue
        found.append(
            f"{s['env']} ({s['scale']} scale, {s['env_steps']:,} steps): "
            f"{fmt(s['final_score'])} ± {fmt(s['final_score_std'])}"
        )
    return "; ".join(found) or "none committed"


def code_versions(ctx: Context) -> str:
    """Each code version the runs were made with, and how many runs (a shared run counts once)."""
    by_path = {
        r.path: str(r.summary.get("code_version", "unknown"))
        for groups in ctx.runsets.values()
        for g in groups.values()
        for r in g.runs.values()
    }
    versions: dict[str, int] = {}
    for v in by_path.values():
        versions[v] = versions.get(v, 0) + 1
    return ", ".join(f"`{v}` ({n})" for v, n in sorted(versions.items())) or "none"


def resumed_runs(ctx: Context) -> str:
    """The runs that continued from a checkpoint after a stop (``resumed`` in their summary),
    as ``scale/env/variant`` with their seeds."""
    seeds: dict[str, set[int]] = {}
    for groups in ctx.runsets.values():
        for g in groups.values():
            for r in g.runs.values():
                if r.summary.get("resumed"):
                    variant, env, scale = r.path.parent, r.path.parent.parent, r.path.parents[3]
                    seeds.setdefault(f"{scale.name}/{env.name}/{variant.name}", set()).add(r.seed)
    total = sum(len(s) for s in seeds.values())
    listed = "; ".join(
        f"`{k}` seed{'s' if len(v) > 1 else ''} {','.join(map(str, sorted(v)))}"
        for k, v in sorted(seeds.items())
    )
    return f"{total}: {listed}" if total else "none"


def draw_figures(ctx: Context, out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, sweep in ctx.plan.sweeps.items():
        if sweep.kind not in FIGURE_KINDS:  # a table, or the robustness study (a section)
            continue
        scale = sweep.reproduce_at
        draw = lambdas_figure if sweep.kind == "lambdas" else curves_figure
        groups = ctx.runsets[name]
        num_envs = next((g.num_envs() for g in groups.values() if g.num_envs()), None)
        budget = describe_budget(sweep.budgets[scale], num_envs)
        fig = draw(sweep, groups, scale, budget, sweep.seeds[scale])
        paths.append(save_png(fig, out_dir / f"{name}.png"))
    return paths


# --- the report ------------------------------------------------------------------------------


def table1_markdown(ctx: Context) -> str:
    t1 = ctx.plan.sweeps["table1"]
    table = build_table1(
        ctx.runsets["table1"],
        ctx.published,
        list(t1.envs),
        t1.reproduce_at,
        describe_budget(t1.budgets[t1.reproduce_at], 16),
        t1.seeds[t1.reproduce_at],
    )
    return to_markdown(table, title=False)


def linked_figures(ctx: Context, claim: Claim) -> list[str]:
    return [a for a in claim.artefacts if ctx.plan.sweeps[a].kind in FIGURE_KINDS]


def report_text(
    ctx: Context,
    results: list[ClaimResult],
    moved_section: str = "",
    precision_section: str = "",
    found: Study | None = None,
) -> str:
    """The report; ``found``: the robustness study (:func:`study`), if there is one."""
    return render.page(
        results,
        list(CLAIMS),
        figures=[linked_figures(ctx, c) for c in CLAIMS],
        table1=table1_markdown(ctx),
        peers=peer_checks(ctx),
        largest=largest_lambdas(ctx),
        experts=experts(ctx),
        inventory=inventory(ctx),
        versions=code_versions(ctx),
        resumed=resumed_runs(ctx),
        paired_error={n: false_positive_rate("paired", n) for n in (MIN_SEEDS, 10)},
        moved=moved_section,
        appendices=[precision_section] if precision_section else [],
        robustness=(
            [*render.robustness_section(found), "![robustness](reproduction/robustness.png)", ""]
            if found is not None
            else []
        ),
        robustness_verdicts=render.robustness_verdicts(found) if found is not None else None,
    )


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


# the modules whose code decides a verdict (the rest words it): the rules "before" was judged by
RULE_MODULES = ("claims.py", "reproduction.py", "runs.py", "scores.py", "stats.py")


def rules_digest() -> str:
    """A short hash of the verdict rules' source (:data:`RULE_MODULES`)."""
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for name in RULE_MODULES:
        digest.update(name.encode() + b"\0" + (here / name).read_bytes())
    return digest.hexdigest()[:12]


def write_before(
    results: str | Path,
    commit: str,
    out: str | Path = moved.BEFORE,
    sweeps: str | Path = "sweeps",
    published: str | Path = "paper/published_table1.csv",
) -> Path:
    """Judge the runs of an older results tree (``commit``'s, extracted to ``results``) by the
    current rules and save the verdicts as the report's *before*, so that the moved section
    compares runs, not rules."""
    ctx = load_context(results, sweeps, published)
    saved = {
        "made_from": {
            "commit": commit,
            "file": f"the runs committed at {commit[:7]}, judged by today's rules",
            "rules": rules_digest(),
            "command": (
                f"mkdir -p /tmp/before && git archive {commit[:7]} results | tar -x -C /tmp/before "
                "&& python -m "
                "mpac.report before --results /tmp/before/results --commit "
                f"{commit} --out {out}"
            ),
        },
        "claims": to_json(compute_all(ctx)),
    }
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    _write(out, json.dumps(saved, indent=1, allow_nan=False) + "\n")
    return out


def make_report(
    out: str | Path = "paper/REPRODUCTION.md",
    results: str | Path = "results",
    sweeps: str | Path = "sweeps",
    published: str | Path = "paper/published_table1.csv",
    before: str | Path = moved.BEFORE,
) -> list[Path]:
    """Write the report, its figures (``<out dir>/reproduction/*.png``), the computed claims
    (``<out dir>/reproduction/claims.json``), given the verdicts before the rerun (``before``),
    whether each moved (``reproduction/moved.json``), and with the robustness sweep in the plan,
    the robustness study (``reproduction/robustness.json``); returns the paths. The precision
    evidence is read from ``<results>/bench/``."""
    out = Path(out)
    ctx = load_context(results, sweeps, published)
    computed = compute_all(ctx)
    found = study(ctx, {r.number: r for r in computed})
    figure_dir = out.parent / "reproduction"
    figures = draw_figures(ctx, figure_dir)
    if found is not None:
        figures.append(save_png(study_figure(found), figure_dir / "robustness.png"))
    after = to_json(computed)
    written = []
    moved_text = ""
    saved = moved.load_before(before)
    if saved is not None:
        compared_verdicts = moved.compare_verdicts(saved["claims"], after, list(CLAIMS))
        read = moved.identities_read(ctx.runsets)
        moved_text = moved.section(compared_verdicts, saved["made_from"], read, rules_digest())
        moved_json = figure_dir / "moved.json"
        _write(moved_json, json.dumps(compared_verdicts, indent=1, allow_nan=False) + "\n")
        written.append(moved_json)
    evidence = precision.load(ctx.results / "bench")
    figure_name = None
    if evidence is not None:
        figure_name = precision.ALE_PRECISION.stem
        figures.append(precision.figure(evidence, figure_dir / f"{figure_name}.png"))
    precision_text = precision.section(evidence, figure_name=figure_name)
    out.parent.mkdir(parents=True, exist_ok=True)
    _write(out, report_text(ctx, computed, moved_text, precision_text, found))
    claims_json = figure_dir / "claims.json"
    _write(claims_json, json.dumps(after, indent=1, allow_nan=False) + "\n")
    if found is not None:
        study_json = figure_dir / "robustness.json"
        _write(study_json, json.dumps(to_json(found), indent=1, allow_nan=False) + "\n")
        written.append(study_json)
    return [out, *figures, claims_json, *written]
