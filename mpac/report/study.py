"""The robustness study: each claim re-evaluated under each alternative reading of the paper
(``readings.yaml``; ``paper/CHOICES.md``), its groups in place of the baseline's, on the study's
seeds, against the baseline on the same seeds. A reading *changes* a claim when the two verdicts
differ (both tested); a claim is *robust* when some reading tested it and none changes it, and
*undecided* where the baseline on the study's seeds is not the baseline on every seed, part by
part. A part against a rerun A2C that did not learn is inconclusive.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mpac.plan.sweeps import SweepError
from mpac.report import claims as cl
from mpac.report.claims import CLAIMS, INCONCLUSIVE, NOT_TESTED, PENDING, Claim, ClaimResult, Group
from mpac.report.runs import RunSet, seeds_text
from mpac.report.scores import BETTER, MIN_SEEDS, learned
from mpac.report.verdicts import Context, combine, compute, finish

STUDY = "robustness"  # the sweep (sweeps/robustness.yaml) with the readings' runs
BASE_ENV = "pendulum"  # the env of the claims a reading re-evaluates (Figs. 1a, 1b, 2)
NOT_RUN = "not run"  # a cell of a claim the reading does not re-evaluate
ROBUST = "robust"  # some reading tested the claim, and none changes its verdict
NOT_ROBUST = "not robust"  # some reading changes it
# every reading that re-evaluates the claim left it untestable or not testable: none tested it
UNTESTED = "untested"
# the study cannot say: its seeds do not reproduce the baseline part by part
UNDECIDED = "undecided"


@dataclass(frozen=True)
class Reading:
    id: str
    label: str  # the table's row name
    change: str  # what it reads differently, in words
    why: str  # one line: why it could flip a verdict
    overrides: tuple[str, ...]  # the mpac.train overrides that make it (the sweep's variants')
    alters: tuple[str, ...]  # algos or preferences of the baseline variants it changes
    claims: tuple[int, ...]  # the claims re-evaluated under it
    runs: tuple[tuple[str, Group], ...]  # baseline variant id -> the group that carries it
    kept: tuple[tuple[str, str], ...] = ()  # baseline variants it changes, read as they are: why
    scope: str = ""  # why the other claims are not re-evaluated under it

    def substitute(self, group: Group) -> Group:
        """The group that stands in for ``group`` under this reading (itself if none does)."""
        if group.env != BASE_ENV:
            return group
        return dict(self.runs).get(group.variant, group)


READINGS: tuple[Reading, ...] = cl.load_declared(Path(__file__).with_name("readings.yaml"), Reading)


def check_facts(check: Any) -> list[str]:
    """The fact names a check reads (its str fields, and the strs of its tuple fields)."""
    values = [getattr(check, f.name) for f in dataclasses.fields(check)]
    return [v for value in values for v in (value if isinstance(value, tuple) else (value,))
            if isinstance(v, str)]  # fmt: skip


def decisive(claim: Claim) -> Claim:
    """The claim with only what decides its verdict: its parts that are not ours, its gates and
    caveats, and the facts they read."""
    parts = tuple(p for p in claim.parts if not p.ours)
    checks = [*(c for p in parts for c in p.checks), *claim.gates, *claim.caveats]
    named = {k for c in checks for k in check_facts(c)}
    facts = {k: m for k, m in claim.facts.items() if k in named}
    return dataclasses.replace(claim, facts=facts, parts=parts)


def studied_artefacts(readings: tuple[Reading, ...] = READINGS) -> list[str]:
    """The sweeps other than the study's whose runs it reads: the baselines of the claims it
    re-evaluates, and the runs of a reading that come from another sweep (Acrobot's)."""
    numbers = {n for r in readings for n in r.claims}
    found = {g.artefact for c in CLAIMS if c.number in numbers
             for g in cl.groups_in(decisive(c).facts)}  # fmt: skip
    found |= {g.artefact for r in readings for _, g in r.runs}
    return sorted(found - {STUDY})


@dataclass
class StudyCell:
    reading: str
    verdict: str  # the claim's verdict under the reading, or NOT_RUN
    changes: bool | None  # the verdict differs from the baseline's on the same seeds (both tested)
    result: ClaimResult | None
    unlearned: list[dict[str, Any]] = field(default_factory=list)  # rerun A2Cs that did not learn


@dataclass
class StudyRow:
    claim: int
    title: str
    baseline: ClaimResult  # every seed of its sweeps: the report's verdict
    on_seeds: ClaimResult  # the study's seeds: what a reading is set against
    cells: list[StudyCell]
    robust: str
    seeds_suffice: bool | None  # the study's seeds give every part the baseline's state
    tested_by: int = 0


@dataclass
class Study:
    seeds: tuple[int, ...]
    readings: list[dict[str, Any]]
    rows: list[StudyRow]


def on_seeds(ctx: Context, seeds: tuple[int, ...]) -> Context:
    """The context with every group narrowed to ``seeds``."""
    keep = set(seeds)

    def narrowed(rs: RunSet) -> RunSet:
        return RunSet(rs.env, rs.variant, tuple(s for s in rs.seeds if s in keep),
                      {s: r for s, r in rs.runs.items() if s in keep},
                      {s: why for s, why in rs.stale.items() if s in keep})  # fmt: skip

    runsets = {a: {k: narrowed(rs) for k, rs in g.items()} for a, g in ctx.runsets.items()}
    return dataclasses.replace(ctx, runsets=runsets)


def tested(verdict: str) -> bool:
    return verdict not in (PENDING, NOT_RUN, NOT_TESTED)


def unlearned_a2c(claim: Claim, reading: Reading, ctx: Context) -> dict[Group, dict[str, Any]]:
    """The A2C groups that ``reading`` reruns and ``claim`` reads which did not learn (final
    against step-0 evaluations, paired by run)."""
    rerun, out = {g for _, g in reading.runs}, {}
    for g in cl.groups_in(claim.facts):
        rs = ctx.of(g)
        if g in rerun and rs.variant.algo == "a2c" and rs.n >= MIN_SEEDS:
            gain = learned(rs).paired
            if gain.relation != BETTER:
                out[g] = {"group": rs.variant.label, "gain": gain.diff}
    return out


def against_unlearned(claim: Claim, result: ClaimResult, idle: dict, ctx: Context) -> ClaimResult:
    """Each part that reads an A2C that learned nothing made inconclusive; the verdict again."""
    for spec, found in zip(claim.parts, result.parts, strict=True):
        read = {g for c in spec.checks for k in check_facts(c) if k in claim.facts
                for g in claim.facts[k].groups_read(ctx)}  # fmt: skip
        if read & set(idle):
            for check in found["checks"]:
                for r in check["rows"]:
                    r.update(state=INCONCLUSIVE, reason="against an A2C that did not learn")
                check["state"] = INCONCLUSIVE
            found["state"] = INCONCLUSIVE
    result.verdict = combine([p["state"] for p in result.parts])
    return result


def study_cell(claim: Claim, reading: Reading, ctx: Context, baseline: ClaimResult) -> StudyCell:
    artefacts = {g.artefact for _, g in reading.runs}
    if claim.number not in reading.claims or not artefacts <= set(ctx.plan.sweeps):
        return StudyCell(reading.id, NOT_RUN, None, None)
    swapped = cl.swap_groups(decisive(claim), reading.substitute)
    result = compute(swapped, ctx)
    idle = unlearned_a2c(swapped, reading, ctx) if result.parts else {}
    if idle:
        result = against_unlearned(swapped, result, idle, ctx)
    changes = result.verdict != baseline.verdict if tested(result.verdict) and tested(
        baseline.verdict) else None  # fmt: skip
    return StudyCell(reading.id, result.verdict, changes, result, list(idle.values()))


def robustness_of(on: ClaimResult, cells: list[StudyCell], suffice: bool | None) -> str:
    if suffice is False:  # a change against seeds that are not the baseline's says nothing
        return UNDECIDED
    if any(c.changes for c in cells):
        return NOT_ROBUST
    if not tested(on.verdict) or any(c.verdict == PENDING for c in cells):
        return PENDING
    return ROBUST if any(c.changes is not None for c in cells) else UNTESTED


def study(ctx: Context, baselines: dict[int, ClaimResult] | None = None,
          seeds: tuple[int, ...] | None = None,
          readings: tuple[Reading, ...] = READINGS) -> Study | None:  # fmt: skip
    """Every claim some reading re-evaluates, under every reading; None without the study's
    sweep. ``baselines``: the report's results (on every seed), if already computed."""
    if STUDY not in ctx.plan.sweeps:
        return None
    runs_of = ctx.plan.sweeps[STUDY].seeds[ctx.plan.scale_of(STUDY, ctx.at)]
    seeds = tuple(seeds or runs_of)
    if not set(seeds) <= set(runs_of):  # a reading's groups have no other runs than these
        raise SweepError(f"the robustness study runs seeds {seeds_text(runs_of)}; seeds "
                         f"{seeds_text(seeds)} ask for runs it does not make")  # fmt: skip
    narrow, rows = on_seeds(ctx, seeds), []
    numbers = {n for r in readings for n in r.claims}
    for claim in (c for c in CLAIMS if c.number in numbers):
        baseline = (baselines or {}).get(claim.number) or finish(compute(claim, ctx), claim, ctx)
        on = compute(decisive(claim), narrow)
        cells = [study_cell(claim, r, narrow, on) for r in readings]
        decided = [p["state"] for p in baseline.parts if not p["ours"]]
        suffice = None if not (tested(baseline.verdict) and tested(on.verdict)) else (
            on.verdict == baseline.verdict and [p["state"] for p in on.parts] == decided)
        rows.append(StudyRow(claim.number, claim.title, baseline, on, cells,
                             robustness_of(on, cells, suffice), suffice,
                             sum(c.changes is not None for c in cells)))  # fmt: skip
    described = [{"id": r.id, "label": r.label, "change": r.change, "why": r.why,
                  "overrides": list(r.overrides), "claims": list(r.claims), "scope": r.scope,
                  "runs": {v: dataclasses.asdict(g) for v, g in r.runs}, "kept": dict(r.kept)}
                 for r in readings]  # fmt: skip
    return Study(seeds, described, rows)
