"""Every result of the report, computed once into ``claims.json``: the measures each claim names,
the state of each check on the verdict scale, each claim's verdict and confidence. Templates only
word what is here. Groups that share seeds are compared paired (:mod:`.scores`); confidence falls
a level for each failing caveat and for weak evidence (an interval off 0 with a Wilcoxon p > 0.05).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from mpac.plan.cost import env_info
from mpac.plan.sweeps import REPRODUCTION, Plan, describe_budget, load_sweeps
from mpac.report import claims as cl
from mpac.report import scores as sc
from mpac.report.claims import (
    CONTRADICTED,
    INCONCLUSIVE,
    NOT_TESTED,
    PARTLY,
    PENDING,
    REPRODUCED,
    Context,
    compared_row,
    pending,
)  # fmt: skip
from mpac.report.runs import RunSet, load_groups, num_envs
from mpac.report.stats import false_positive_rate
from mpac.report.table import load_published

LEVELS = ("low", "medium", "high")


def load_context(results: str | Path = "results", sweeps: str | Path = "sweeps",
                 published: str | Path | None = "paper/published_table1.csv",
                 scale: str = REPRODUCTION) -> Context:  # fmt: skip
    """Every sweep's runs at ``scale`` (by default each at its ``reproduce_at``)."""
    plan = load_sweeps(sweeps)
    runsets = load_groups(plan, list(plan.sweeps), results, scale)
    table = None if published is None else load_published(published)
    return Context(plan, Path(results), runsets, table, scale)


def budget_share(plan: Plan, artefact: str) -> dict[str, Any]:
    """An artefact's training steps at its reproduction scale, as a share of the paper's."""
    sweep = plan.sweeps[artefact]
    mine, theirs = sweep.budgets[sweep.reproduce_at], sweep.budgets["paper"]
    steps = mine["epochs"] * mine["steps_per_epoch"]
    share = steps / (theirs["epochs"] * theirs["steps_per_epoch"])
    return {"share": share, "scale": sweep.reproduce_at}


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


def judge(check: cl.Check, facts: dict, ctx: Context) -> dict[str, Any]:
    rows = check.judge(facts, ctx)
    return {"kind": type(check).__name__, "state": combine([r["state"] for r in rows]),
            "rows": rows}  # fmt: skip


def claim_groups(claim: cl.Claim, ctx: Context) -> list[RunSet]:
    """The groups a claim's facts read that make it pending, each once."""
    read = dict.fromkeys(g for m in claim.facts.values() for g in m.groups_read(ctx))
    return [ctx.of(g) for g in read]


def compute(claim: cl.Claim, ctx: Context) -> cl.ClaimResult:
    """Measure what the claim reads, then decide: pending, a failed gate, or its parts."""
    facts = {k: m.measure(ctx) for k, m in claim.facts.items()}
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
