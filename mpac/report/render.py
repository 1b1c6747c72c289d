"""Markdown from computed claims (:class:`mpac.report.claims.ClaimResult`): the only place that
words the claims' numbers. Each part type has one function for what was found; each block type
one renderer; ``Text`` templates are filled through :class:`Shown`, whose format specs are listed
in :data:`FORMATS`. Sections of their own (:mod:`.moved`, :mod:`.precision`) word theirs with
the same formatters and are passed to :func:`page` whole.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from mpac.report.claims import (
    LAMBDA_NAMES,
    MIN_SEEDS,
    PENDING,
    SUPPORTED,
    AsideTable,
    Claim,
    ClaimResult,
    Compared,
    ConstraintTable,
    PartResult,
    PublishedTable,
    Table,
    Text,
    WeightTable,
)
from mpac.report.readings import NOT_ROBUST, NOT_RUN, ROBUST, UNDECIDED, UNTESTED
from mpac.report.scores import BETTER, NO_DIFFERENCE, SCORE_TEXT, WORSE
from mpac.report.stats import Estimate

# --- numbers ------------------------------------------------------------------------------------


def fmt(x: float, digits: int = 3) -> str:
    if math.isnan(x):
        return "n/a"
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def fmt_est(e: Estimate, digits: int = 3) -> str:
    if not e.has_interval:
        return fmt(e.mean, digits)
    return f"{fmt(e.mean, digits)} [{fmt(e.low, digits)}, {fmt(e.high, digits)}]"


def fmt_p(p: float) -> str:
    return "n/a" if math.isnan(p) else f"{p:.2g}"


def paired_text(c: Compared) -> str:
    """The paired test in words: the median difference [CI] and the Wilcoxon p."""
    pr = c.paired
    if pr is None:
        return ""
    if pr.identical:
        return f"identical evaluation curves in {pr.same} of {pr.n} seeds"
    return f"median paired difference {fmt_est(pr.diff)}, Wilcoxon p = {fmt_p(pr.p)}"


def weak(c: Compared) -> bool:
    """A paired difference whose interval excludes 0 while its Wilcoxon p is above 0.05."""
    pr = c.paired
    return pr is not None and c.relation in (BETTER, WORSE) and not pr.p <= 0.05


def relation_text(c: Compared) -> str:
    unpaired = f"P(X > Y) = {fmt_est(c.comparison.poi, 2)}"
    if c.paired is None:
        return f"{c.relation}, {unpaired}"
    caveat = " (weak evidence: Wilcoxon p above 0.05)" if weak(c) else ""
    return f"{c.relation}{caveat}: {paired_text(c)}; unpaired {unpaired}"


def by_relation(rows: list[Compared], name: Callable[[Compared], str], joint: str) -> str:
    """``better: a, b; no detectable difference: c``: comparisons grouped by their relation."""
    found: dict[str, list[str]] = {}
    for c in rows:
        found.setdefault(c.relation, []).append(name(c))
    return "; ".join(f"{r}{joint}{', '.join(xs)}" for r, xs in sorted(found.items()))


def tally(rows: list[Compared]) -> str:
    counts: dict[str, int] = {}
    for c in rows:
        counts[c.relation] = counts.get(c.relation, 0) + 1
    return ", ".join(f"{r} on {n}" for r, n in sorted(counts.items()))


def lambda_path(gaps: dict[str, Any]) -> str:
    if gaps["peak"] is None:
        return "has no runs"
    return (
        f"peaks at {fmt(gaps['peak'])} at step {gaps['peak_step']:,} of {gaps['last_step']:,} "
        f"(mean over seeds) and is {fmt(gaps['end'])} over the last 10%"
    )


FORMATS: dict[str, Callable[[Any], str]] = {
    "num": fmt,
    "est": fmt_est,
    "rel": relation_text,
    "tally": tally,
    "path": lambda_path,
    "share": lambda b: f"{b['share']:.2%} of the paper's training steps ({b['scale']} scale)",
    "better": lambda better: "better" if better else "no better",
    "n_better": lambda rows: str(sum(c.relation == "better" for c in rows)),
    "len": lambda rows: str(len(rows)),
    "outcomes": lambda counts: ", ".join(f"{o} on {n}" for o, n in dict(counts).items()),
    "aside": lambda found: aside_text(found),
    "unbound": lambda found: unbound_text(found),
    "control": lambda found: "; ".join(control_text(r) for r in found["rows"]),
}


def pending_text(groups: list[dict[str, Any]]) -> str:
    return "; ".join(
        f"{g['env']} / {g['variant']}: {g['n']} of {g['seeds']} seeds finished" for g in groups
    )


def aside_text(found: dict[str, Any]) -> str:
    """An Aside in one line: pending and what is missing, or each comparison's relation."""
    if found["pending"]:
        return f"pending: runs missing ({pending_text(found['pending'])})"
    return "; ".join(f"{c.comparison.x}: {relation_text(c)}" for c in found["rows"])


def unbound_text(found: dict[str, Any]) -> str:
    """Where an EntropyBound's threshold is at or above log |A|: the constraint cannot bind."""
    if not found["envs"]:
        return "no variant there has the entropy preference"
    if not found["unbound"]:
        return "the entropy threshold is below log |A| on every env, so the constraint can bind"
    return "; ".join(
        f"on {env} the entropy threshold {b['threshold']:g} is above log {b['actions']} = "
        f"{b['bound']:.2f}, the largest KL to uniform over its {b['actions']} actions, so the "
        "entropy constraint can never bind there and its multiplier stays 0"
        for env in found["unbound"]
        for b in [found["envs"][env]]
    )


def control_text(r: dict[str, Any]) -> str:
    name = LAMBDA_NAMES.get(r["preference"], f"lambda_{r['preference']}")
    return (
        f"{name} ends at {fmt(r['final_lambda'].mean)} with its constraint at "
        f"{fmt(r['final_value'].mean)} against a threshold of {fmt(r['threshold'])}, within it in "
        f"{r['within_share']:.0%} of epochs, engaged in {r['engaged']} and settled in "
        f"{r['settled_runs']} of {r['n']} runs"
    )


class Shown:
    """A computed value as a template sees it: fields and keys by ``.`` and ``[]``, printed by
    the spec's entry of :data:`FORMATS` (or Python's own format spec)."""

    __slots__ = ("_shown",)  # the one attribute of its own, so that any other name is a field

    def __init__(self, value: Any):
        self._shown = value

    def __getattr__(self, name: str) -> Shown:
        value = self._shown
        return Shown(value[name] if isinstance(value, dict) else getattr(value, name))

    def __getitem__(self, key: Any) -> Shown:
        return Shown(self._shown[key])

    def __format__(self, spec: str) -> str:
        if spec in FORMATS:
            return FORMATS[spec](self._shown)
        return format(self._shown, spec)


def fill(template: str, result: ClaimResult) -> str:
    names = {k: Shown(v) for k, v in result.facts.items()}
    names.update({p.values["id"]: Shown(p.values) for p in result.parts if "id" in p.values})
    return template.format_map(names)


# --- tables ------------------------------------------------------------------------------------

COMPARISON_HEADER = (
    "| X | Y | score | paired: median X - Y [95% CI] | Wilcoxon p | same curve (seeds) "
    "| margin | IQM of X [95% CI] | IQM of Y [95% CI] | P(X > Y) [95% CI] | n (X, Y) | X is |\n"
    "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"
)


def comparison_row(row: Compared) -> str:
    c, n, pr = row.comparison, row.n, row.paired
    if pr is None:
        paired_cells = "unpaired | | | "
    else:
        same = f"{pr.same} of {pr.n}" + (" (identical)" if pr.identical else "")
        paired_cells = f"{fmt_est(pr.diff)} | {fmt_p(pr.p)} | {same} | {fmt(pr.margin)}"
    return (
        f"| {c.x} | {c.y} | {SCORE_TEXT.get(c.score, c.score)} | {paired_cells} "
        f"| {fmt_est(c.x_iqm)} | {fmt_est(c.y_iqm)} | {fmt_est(c.poi, 2)} | {n[0]}, {n[1]} "
        f"| **{row.relation}**{' (weak)' if weak(row) else ''} |"
    )


def comparison_table(rows: list[Compared]) -> str:
    note = (
        "\n\n*X is*: the paired test where the groups share seeds (the interval of the median "
        "per-seed difference above or below 0; *identical* when the curves are equal seed for "
        "seed, not compared), else rliable's unpaired P(X > Y); *(weak)*: the interval "
        "excludes 0 while the Wilcoxon p is above 0.05. *Margin*: the non-inferiority margin, 5% "
        "of the observed range."
    )
    return "\n".join([COMPARISON_HEADER, *(comparison_row(r) for r in rows)]) + note


def constraint_table(found: dict[str, Any]) -> str:
    lines = [
        "| run group | preference | threshold | epochs within it (all of training) "
        "| settles from epoch (runs) | multiplier engaged (runs) | epochs with lambda > 0 "
        "| final constraint value, IQM [95% CI] | runs meeting it at the end "
        "| final lambda, IQM [95% CI] | epochs where lambda moved as the rule says "
        "| runs where lambda rose, then fell back to 0 |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in found["rows"]:
        a, t = r["agree"], r["total"]
        settled = "never" if r["settled"] is None else f"{r['settled']:g}"
        moved = f"{a} of {t} ({100 * a / max(t, 1):.1f}%)" if r["engaged"] else "untestable"
        if r.get("same_as"):  # counted once, under the group named
            moved += f"; the runs of {r['same_as']}, seed for seed, counted there"
        lines.append(
            f"| {r['group']} | {r['preference']} | {fmt(r['threshold'])} "
            f"| {r['within']} of {r['epochs']} ({r['within_share']:.0%}) "
            f"| {settled} ({r['settled_runs']} of {r['n']}) | {r['engaged']} of {r['n']} "
            f"| {r['active_share']:.0%} | {fmt_est(r['final_value'])} | {r['met']} of {r['n']} "
            f"| {fmt_est(r['final_lambda'], 2)} | {moved} | {r['returned']} of {r['n']} |"
        )
    return "\n".join(lines)


def weight_table(found: dict[str, Any]) -> str:
    lines = [
        "| preference | largest lambda (seed mean of run maxima) "
        "| epoch where lambda * d / entropy term peaks | lambda * d there | entropy term there "
        "| ratio |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for pref, w in found["prefs"].items():
        epoch = "n/a" if w["epoch"] is None else str(w["epoch"])
        lines.append(
            f"| {pref} | {fmt(w.get('lambda', math.nan))} | {epoch} | {fmt(w['term'])} "
            f"| {fmt(w['entropy'])} | {fmt(w['ratio'])} |"
        )
    return "\n".join(lines)


def published_table(found: dict[str, Any]) -> str:
    lines = [
        f"| {r['game']} | {r['mpac']} | {r['best']} | {r['rel']:+.1%} "
        f"| {'higher' if r['rel'] > 0 else 'lower'} |"
        for r in found["rows"]
    ]
    return "\n".join(
        [
            "| game | M-PAC (paper) | best of A2C, PPO (paper) | M-PAC vs best | |",
            "|---|---:|---:|---:|---|",
            *lines,
        ]
    )


def _rows(result: ClaimResult, ids: tuple[str, ...]) -> list[Compared]:
    out: list[Compared] = []
    for i in ids:
        fact = result.facts[i]
        out += fact if isinstance(fact, list) else [fact]
    return out


def block(b: Any, result: ClaimResult) -> str | None:
    if isinstance(b, Text):
        return None if b.needs and result.facts.get(b.needs) is None else fill(b.template, result)
    if isinstance(b, Table):
        return comparison_table(_rows(result, b.facts))
    if isinstance(b, ConstraintTable):
        return constraint_table(result.facts[b.fact])
    if isinstance(b, PublishedTable):
        return published_table(result.facts[b.fact])
    if isinstance(b, WeightTable):
        return weight_table(result.facts[b.fact])
    if isinstance(b, AsideTable):
        rows = result.facts[b.fact]["rows"]
        return comparison_table(rows) if rows else None
    raise TypeError(f"no renderer for {type(b).__name__}")


# --- parts: what was found, per part type ------------------------------------------------------


def _gap_kind(v: dict[str, Any]) -> str:
    return "median paired difference" if v.get("paired") else "IQM gap"


def _found_early_gain(v: dict[str, Any]) -> str:
    return (
        f"early {relation_text(v['early'])}; {_gap_kind(v)} {fmt(v['gap_early'])} early, "
        f"{fmt(v['gap_late'])} late"
    )


def _found_ends_above(v: dict[str, Any]) -> str:
    g = v["gaps"]
    a, b = LAMBDA_NAMES.get(g["a"], g["a"]), LAMBDA_NAMES.get(g["b"], g["b"])
    return (
        f"{a} - {b} is {fmt_est(g['early'])} over the first 10%, {fmt_est(g['late'])} over the "
        f"last 10%; {a} {lambda_path(g)}"
    )


def _found_not_worse(v: dict[str, Any]) -> str:
    rows = [
        f"{c.comparison.x}: identical to {c.comparison.y}, not compared"
        if c.relation == "identical"
        else f"{c.comparison.x}: {fmt_est(c.paired.diff)} against a margin of "
        f"-{fmt(c.paired.margin)}"
        if c.paired is not None
        else f"{c.comparison.x}: unpaired"
        for c in v["comparisons"]
    ]
    verdict = "worse by more than the margin possible for " + ", ".join(v["failing"])
    return "; ".join(rows) + ("; " + verdict if v["failing"] else "")


def _found_held(v: dict[str, Any]) -> str:
    rows = v["short"] or v["rows"]
    shown = ", ".join(
        f"{r['group']} / {r['preference']} {r['within_share']:.0%}"
        # a constraint still violated at the end, whatever the share over training
        + (
            f" (met at the end in {r['met']} of {r['n']} runs)"
            if 2 * r.get("met", r["n"]) <= r["n"]
            else ""
        )
        for r in rows
    )
    return ("below the share: " if v["short"] else "all rows: ") + shown


def _found_follows(v: dict[str, Any]) -> str:
    if not v["total"]:
        return "no multiplier engaged: untestable under this reading"
    idle = f"; never engaged, so not counted: {', '.join(v['idle'])}" if v["idle"] else ""
    low = v.get("lowest")
    lowest = (
        f"; the least: {low['cell']}, {low['agree']} of {low['total']} "
        f"({low['agree'] / low['total']:.1%})"
        if low
        else ""
    )
    return f"{v['hits']} of {v['total']} epochs in play ({v['share']:.1%}){lowest}{idle}"


def _found_controls(v: dict[str, Any]) -> str:
    w = v["weight"]
    if w["epoch"] is None:
        return "no entropy term logged"
    control = "; ".join(control_text(r) for r in v["rows"]) or "no such constraint"
    return (
        f"lambda * d peaks at {fmt(w['ratio'])} of the entropy term (epoch {w['epoch']}: "
        f"{fmt(w['term'])} against {fmt(w['entropy'])}); {control}"
    )


def _found_engaged(v: dict[str, Any]) -> str:
    return "; ".join(control_text(r) for r in v["rows"]) or "no such constraint"


FOUND: dict[str, Callable[[dict[str, Any]], str]] = {
    "Expect": lambda v: relation_text(v["comparison"]),
    "NotWorse": _found_not_worse,
    "HeldThroughout": _found_held,
    "LambdaFollows": _found_follows,
    "UsedThroughout": lambda v: f"lambda_{v['pref']} above 0 in {v['share']:.0%} of epochs",
    "Controls": _found_controls,
    "Engaged": _found_engaged,
    "StartsAbove": lambda v: (
        f"{_found_ends_above(v)}; {LAMBDA_NAMES.get(v['gaps']['b'], v['gaps']['b'])} over the "
        f"first 10% minus over the last 10%: {fmt_est(v['gaps']['b_fall'])}"
    ),
    "EarlyGain": _found_early_gain,
    "EndsAbove": _found_ends_above,
    "StaysZero": lambda v: (
        f"the largest logged is {fmt(v['largest'])}; it left 0 in {v['left_zero']} of "
        f"{v['runs']} runs"
    ),
    "AtScale": lambda v: f"{v['artefact']} at {v['scale']} scale",
    "AleTally": lambda v: FORMATS["outcomes"](v["found"]),
}


def part_text(p: PartResult) -> str:
    return f"*{p.text}* (found: {FOUND[p.kind](p.values)})"


def not_shown(p: PartResult) -> bool:
    """A superiority part that failed on no detectable difference: absence of evidence, not
    evidence against (its interval still holds gains)."""
    c = p.values.get("comparison") if p.kind == "Expect" else None
    return not p.holds and isinstance(c, Compared) and c.relation == NO_DIFFERENCE


def holds_text(p: PartResult) -> str:
    if p.holds:
        return "holds"
    if p.untestable:
        return "untestable under this reading"
    return "not shown" if not_shown(p) else "does not hold"


def parts_block(result: ClaimResult) -> str:
    lines = [f"- {holds_text(p)}: {part_text(p)}" for p in result.parts]
    return "Parts of the claim:\n\n" + "\n".join(lines)


def why(result: ClaimResult, claim: Claim) -> str:
    """The verdict's reason: what is missing, the failed gate, or the parts (or the claim's own
    wording of its one part)."""
    if result.pending:
        return pending_text(result.pending)
    if result.gate is not None:
        return fill(claim.gates[result.gate].why, result)
    if claim.why:
        return "".join(block(t, result) or "" for t in claim.why)
    by_state: dict[str, list[str]] = {}
    for p in result.parts:
        if not p.holds:
            by_state.setdefault(holds_text(p), []).append(part_text(p))
    if by_state:
        order = ("does not hold", "not shown", "untestable under this reading")
        return "; ".join(
            f"{state}: " + "; ".join(by_state[state]) for state in order if state in by_state
        )
    return "every part holds: " + "; ".join(part_text(p) for p in result.parts)


def parts_held(result: ClaimResult) -> str:
    """How many of a decided claim's parts hold (a dash while pending or behind a gate)."""
    if not result.parts:
        return "-"
    held = sum(p.holds for p in result.parts)
    idle = sum(p.untestable for p in result.parts)
    return f"{held} of {len(result.parts)}" + (f" ({idle} untestable)" if idle else "")


def claim_section(result: ClaimResult, claim: Claim, figures: list[str]) -> list[str]:
    """The claim's section of the report, as lines."""
    out = [f"## Claim {result.number}", "", f"> {result.statement}", ""]
    out += [f"**Verdict: {result.verdict}** ({why(result, claim)}).", ""]
    blocks = [block(b, result) for b in claim.evidence]
    if result.parts and not claim.why:
        blocks.append(parts_block(result))
    for b in blocks:
        if b is not None:
            out += [b, ""]
    for artefact in figures:
        out += [f"![{artefact}](reproduction/{artefact}.png)", ""]
    return out


def verdict_table(
    results: list[ClaimResult], claims: list[Claim], robustness: dict[int, str] | None = None
) -> list[str]:
    """One row per claim; ``robustness``: what the robustness study found per claim
    (:func:`robustness_verdicts`), a column of its own where there is a study."""
    extra = " under our other readings |" if robustness is not None else ""

    def study(r: ClaimResult) -> str:
        if robustness is None:
            return ""
        return f" {robustness.get(r.number, 'not in the robustness study')} |"

    return [
        f"| # | claim | verdict | parts that hold |{extra} why |",
        "|---|---|---|---|" + "---|" * bool(extra) + "---|",
        *(
            f"| {r.number} | {r.statement} | **{r.verdict}** | {parts_held(r)} |{study(r)}"
            f" {why(r, c)} |"
            for r, c in zip(results, claims, strict=True)
        ),
    ]


# --- the peer check -----------------------------------------------------------------------------


def at_p_floor(c: Compared) -> bool:
    """A weak paired result whose exact two-sided Wilcoxon p is at its floor, 2 / 2^n: every
    seed moved the same way, and the weakness is the seed count, not the runs."""
    return weak(c) and math.isclose(c.paired.p, 2 / 2**c.paired.n)


def learned_caveat(c: Compared) -> str:
    """Why a "learned" (or its opposite) is weak evidence, where it is."""
    if not weak(c):
        return ""
    p = fmt_p(c.paired.p)
    if at_p_floor(c):
        side = "above" if c.relation == BETTER else "below"
        return f" (all {c.paired.n} seeds ended {side} their step 0; Wilcoxon p = {p}, its floor)"
    return f" (weak evidence: Wilcoxon p = {p})"


def peer_block(check: dict[str, Any]) -> str:
    rows, verdicts, idle, waiting = [], [], [], []
    for e in check["envs"]:
        if e["pending"]:
            waiting.append(f"{e['env']}: pending: runs missing ({pending_text(e['pending'])})")
            continue
        rows += [*e["against"], *e["learned"]]
        scored = by_relation(e["against"], lambda c: SCORE_TEXT[c.comparison.score], " on ")
        verdicts.append(f"{e['env']}: {scored}")
        if any(c.relation != "better" for c in e["learned"]):
            idle.append(e["env"])
    learned = [
        f"{who} on {e['env']}: "
        + ("learned" if c.relation == BETTER else "did not learn measurably")
        + learned_caveat(c)
        for e in check["envs"]
        for who, c in zip(("ours", "SB3"), e["learned"], strict=False)
    ]
    floors = sorted({c.paired.n for e in check["envs"] for c in e["learned"] if at_p_floor(c)})
    floor_note = "".join(
        f" At n = {n} an exact two-sided Wilcoxon p cannot go below 2 / 2^{n} = {2 / 2**n:.2g},"
        " which is above 0.05: by the report's rule such a result counts as weak evidence, "
        "however large the differences."
        for n in floors
    )
    caveat = (
        f" On {', '.join(idle)} at least one learner did not learn measurably at this "
        "budget (final against step-0 evaluations), so there the check can only show that "
        "both start and stay level, not that they learn alike."
        if idle
        else ""
    )
    # SB3 has no autocast: where ours trains in bf16 the check compares two precisions as well
    mixed = [
        f"{e['env']} (ours {e['precision'][0]}, SB3 {e['precision'][1]})"
        for e in check["envs"]
        if not e["pending"] and len(set(e.get("precision", ()))) > 1
    ]
    precision_note = (
        " The learners trained in different precisions on "
        + ", ".join(mixed)
        + ": a difference here may come from bf16 as well as from the implementation (the "
        'appendix "bf16 against fp32 on ALE" compares the two for ours alone).'
        if mixed
        else ""
    )
    rates = sorted({(min(c.n), e["error_rate"]) for e in check["envs"] if not e["pending"]
                    for c in e["against"]})  # fmt: skip
    error_note = "".join(
        f" At n = {n} seeds a side the rule (the interval of P(X > Y) excludes 0.5) calls two "
        f"groups of one distribution different {rate:.1%} of the time (simulated: "
        "mpac.report.stats.false_positive_rate), not the nominal 5%."
        for n, rate in rates
    )
    artefact = check["artefact"]
    found = []
    if rows:
        found += [
            comparison_table(rows),
            "Ours against SB3, by score: " + "; ".join(verdicts) + "." + error_note,
            "Did each learner learn (final against step-0 evaluations, paired by run): "
            + "; ".join(learned)
            + "."
            + floor_note
            + caveat
            + precision_note,
        ]
    found += waiting
    return "\n\n".join(
        [
            f"**{check['title']}** ({check['scale']} scale: {check['budget']}).",
            *found,
            f"![{artefact}](reproduction/{artefact}.png)",
        ]
    )


# --- the page ----------------------------------------------------------------------------------


def paired_error_text(rates: dict[int, float] | None) -> str:
    """The paired rule's simulated false-positive rate (mpac.report.stats.false_positive_rate)."""
    if not rates:
        return ""
    at = " and ".join(f"{rate:.1%} of trials at n = {n}" for n, rate in sorted(rates.items()))
    fewest = min(rates)
    return (
        " With no true difference (400 simulated pairs of groups drawn from one normal "
        f"distribution), this rule calls one in {at}, against a nominal 5%: a difference "
        "whose Wilcoxon p is above 0.05 is weak evidence (though at n = "
        f"{fewest} the exact two-sided p cannot go below 2 / 2^{fewest} = {2 / 2**fewest:.3g})."
    )


def page(
    results: list[ClaimResult],
    claims: list[Claim],
    figures: list[list[str]],
    table1: str,
    peers: list[dict[str, Any]],
    largest: str,
    experts: str,
    inventory: str,
    versions: str,
    resumed: str = "none",
    paired_error: dict[int, float] | None = None,
    moved: str = "",
    appendices: list[str] | None = None,
    robustness: list[str] | None = None,
    robustness_verdicts: dict[int, str] | None = None,
) -> str:
    """The whole report: the claims' sections, then Table 1, the peer check and the inventory
    (made from the runs by :mod:`mpac.report.reproduction`); ``figures`` are each claim's links;
    ``robustness``: the robustness section, and ``robustness_verdicts`` its finding per claim for
    the verdict table."""
    parts = [
        "# Reproduction report: Multi-Preference Actor Critic",
        "",
        "Made by `snakemake --cores 2 report` (`python -m mpac.report reproduction`) from the "
        "runs committed under `results/`; rebuilding it from the same runs gives this file again. "
        "Do not edit by hand.",
        "",
        "How to read it. Each claim of the paper (the six of the brief this project started from, "
        "PAPER_NOTES.md, which is not part of this repository) is checked with the runs named "
        "beside it, at the scale they were made at: the Pendulum (and Acrobot) figures at the "
        "paper's own budget, the ALE artefacts at the small budget (10M steps x 140 runs do not "
        "fit a laptop; docs/WORKFLOW.md), the ALE peer check at the medium one (1M agent steps, on"
        " Seaquest and Ms. Pac-Man, where public A2C logs show learning by then; whether ours did "
        "is in its section). Variants of one seed share initial weights and env seeds, so groups "
        "that share seeds are compared *paired*, and that is the primary test: X is *better* "
        "(*worse*) than Y when the 95% percentile bootstrap interval of the median per-seed "
        "difference X - Y is above (below) 0, with a Wilcoxon signed-rank p beside it; arms whose "
        "evaluation curves are equal seed for seed are *identical* and not "
        f"compared.{paired_error_text(paired_error)} *Learns faster* and *better* are superiority; "
        "*not worse* is non-inferiority: the interval's low end above minus a margin of 5% of the "
        "observed range (from the step-0 IQM to the better group's IQM). Beside the paired test, "
        "groups are compared as rliable's interquartile mean (IQM) and probability of improvement "
        "P(X > Y), with a stratified percentile bootstrap over seeds (mpac/report/stats.py); where"
        " the seeds are not shared, X differs from Y only when the interval of P(X > Y) excludes "
        "0.5. *Learns faster* means better on the area under the evaluation curve. Constraints are"
        " judged over all of training (the share of epochs within threshold, when they settle, "
        "whether the multiplier engaged), and a part about a multiplier that never engaged, or "
        "about identical arms, is *untestable under this reading*. A claim is *pending* while a "
        f"group it reads has fewer than {MIN_SEEDS} finished seeds, and *not testable at this "
        "scale* when the runs it needs did not learn measurably at their budget (final against "
        "step-0 evaluations of the same seeds, paired), when the constraints it is about never "
        "came under control, or when it is about a budget or a baseline that was not run at this "
        "scale. Where the brief words a claim beyond what the paper says, the claim below is the "
        "paper's, and the section says what differs.",
        "",
        "## Verdicts",
        "",
        *verdict_table(results, claims, robustness_verdicts),
        "",
    ]
    if moved:  # whether each verdict moved with the rerun (mpac/report/moved.py)
        parts += [moved, ""]
    for result, claim, linked in zip(results, claims, figures, strict=True):
        parts += claim_section(result, claim, linked)
    parts += robustness or []
    parts += ["## Table 1, ours beside the paper's", "", table1, ""]
    parts += [
        "## The base learner against a peer (Stable-Baselines3 A2C)",
        "",
        "Our A2C and Stable-Baselines3's A2C with the same settings (mpac/peers/sb3.py: same "
        "envs and preprocessing, network, Adam, n-step returns, coefficients, budget) and the "
        "same evaluation. The one setting that differs is precision on ALE, where ours trains "
        "in bf16 and SB3 in fp32 (said per env below); the runs also draw other random streams "
        "(SB3 initialises the layers in another order and samples actions its own way) and "
        "catch a non-finite loss after the update, not before it, so a seed gives each learner "
        "a statistically equivalent run, not the same one. A correct base learner shows no "
        "detectable difference, but no detectable difference alone does not show the two "
        "equal: read the intervals' width beside it. Each comparison is at 95%, so one score "
        "differing while the others of the same runs do not is weak evidence of a difference.",
        "",
        *[peer_block(check) + "\n" for check in peers],
    ]
    parts += [
        "## Where ours differ from the paper, as far as we can tell",
        "",
        "- ALE runs have a small fraction of the paper's budget, so their scores are those of "
        "early learning and are not comparable with Table 1's 10M-step numbers.",
        "- The multipliers stay small at the paper's lambda learning rate (1e-4, from 0): the "
        f"largest each reached in any Pendulum run is {largest}. A constraint that "
        "does not bind (entropy, in all but a few epochs) leaves lambda at 0, "
        "and a small lambda weighs little against the policy gradient, so M-PAC's curves can "
        "track A2C's closely (runs of one seed share env seeds and initial weights).",
        "- Pendulum learns from reward x 0.1 (`env.hparams.reward_scale`), a choice not in the "
        "paper (paper/CHOICES.md): without it our A2C does not learn Pendulum with the paper's "
        "settings. Returns are reported unscaled.",
        "- Demonstrations come from an A2C expert trained by the workflow at the artefact's "
        "scale, not from the paper's human player on Ms. Pac-Man (paper/DEMONSTRATIONS.md). "
        f"The experts' final evaluation (mean ± std over episodes): {experts}.",
        "- Every other open point of the paper, and our choice for it, is in paper/CHOICES.md.",
        "- A known defect in the ALE runs with conserve (paper/CHOICES.md, *Known defects*): "
        "under bf16 their conserve violation reads the previous policy's log-probabilities "
        "rounded to bf16, so the logged value and lambda_conserve carry a small error of either "
        "sign; no claim reads an ALE conserve constraint, and the fp32 runs (Pendulum, Acrobot, "
        "the robustness study) are not affected.",
        "",
        "## Runs behind this report",
        "",
        inventory,
        "",
        f"Code versions of the runs (commit, number of runs; `-dirty`: the checkout had "
        f"uncommitted changes): {versions}.",
        "Runs that continued from their checkpoint after a stop (`resumed` in `summary.json`; "
        "on ALE, whose emulators have no snapshot, a statistically equivalent continuation, not "
        f"the identical run: paper/CHOICES.md, *Seeds*): {resumed}.",
        "Every run read carries the identity marker the current code computes for it "
        "(mpac/identity.py: the code its kind of run imports, its configs, libraries and "
        "overrides), so a dirty checkout's changes lay outside what decides its numbers; each "
        "run's own settings are in its `config.yaml`.",
        "",
    ]
    for appendix in appendices or []:  # sections of their own (e.g. mpac/report/precision.py)
        parts += [appendix, ""]
    return "\n".join(parts)


# --- the robustness study -----------------------------------------------------------------------


def _key_expect(v: dict[str, Any]) -> str:
    c = v["comparison"]
    if c.paired is None:
        return f"{c.relation}, P(X > Y) {fmt_est(c.comparison.poi, 2)}"
    if c.paired.identical:
        return f"identical in {c.paired.same} of {c.paired.n} seeds"
    return f"{c.relation}, X - Y {fmt_est(c.paired.diff)}"


def _key_not_worse(v: dict[str, Any]) -> str:
    rows = [c for c in v["comparisons"] if c.relation != "identical" and c.paired is not None]
    if not rows:
        return "every arm identical"
    worst = min(rows, key=lambda c: c.paired.diff.low + c.paired.margin)
    return (
        f"lowest CI end {fmt(worst.paired.diff.low)} against -{fmt(worst.paired.margin)} "
        f"({worst.comparison.x})"
    )


def _key_held(v: dict[str, Any]) -> str:
    if not v["rows"]:
        return "no constraint"
    worst = min(v["rows"], key=lambda r: r["within_share"])
    return f"lowest {worst['within_share']:.0%} within ({worst['group']} / {worst['preference']})"


def _key_lambda_gap(v: dict[str, Any], window: str) -> str:
    g = v["gaps"]
    a, b = LAMBDA_NAMES.get(g["a"], g["a"]), LAMBDA_NAMES.get(g["b"], g["b"])
    return f"{a} - {b}, {'first' if window == 'early' else 'last'} 10%: {fmt_est(g[window])}"


def _share(x: float, digits: int = 0) -> str:
    return "n/a" if math.isnan(x) else f"{x:.{digits}%}"


# The number that decides each part type, short enough for a table cell.
KEY: dict[str, Callable[[dict[str, Any]], str]] = {
    "Expect": _key_expect,
    "NotWorse": _key_not_worse,
    "HeldThroughout": _key_held,
    "LambdaFollows": lambda v: (
        f"{_share(v['share'], 1)} of {v['total']} epochs" if v["total"] else "none engaged"
    ),
    "UsedThroughout": lambda v: f"lambda_{v['pref']} > 0 in {_share(v['share'])} of epochs",
    "Controls": lambda v: (
        f"lambda * d / entropy term {fmt(v['weight']['ratio'])}, "
        + ("settles" if v["settles"] else "does not settle")
    ),
    "Engaged": lambda v: "off: " + (", ".join(v["off"]) or "none"),
    "StartsAbove": lambda v: (
        f"{_key_lambda_gap(v, 'early')}; first - last 10% of "
        f"{LAMBDA_NAMES.get(v['gaps']['b'], v['gaps']['b'])}: {fmt_est(v['gaps']['b_fall'])}"
    ),
    "EarlyGain": lambda v: (
        f"early {v['early'].relation}, {_gap_kind(v)} {fmt(v['gap_early'])} early, "
        f"{fmt(v['gap_late'])} late"
    ),
    "EndsAbove": lambda v: _key_lambda_gap(v, "late"),
    "StaysZero": lambda v: f"largest {fmt(v['largest'])}",
    "AtScale": lambda v: f"{v['scale']} scale",
    "AleTally": lambda v: FORMATS["outcomes"](v["found"]),
}


def _cell_text(text: str) -> str:
    """Text for a Markdown table cell."""
    return text.replace("|", "\\|")


def short_groups(result: ClaimResult) -> str:
    """A study cell's groups short of seeds: ``variant n of seeds`` (with the env where it is not
    Pendulum)."""
    return ", ".join(
        f"{'' if g['env'] == 'pendulum' else g['env'] + ' / '}{g['variant']} {g['n']} of "
        f"{g['seeds']}"
        for g in result.pending
    )


def verdict_cell(result: ClaimResult | None, verdict: str, parts: list[int]) -> str:
    """A cell of the claim x reading table: the verdict and the numbers that decide it."""
    if result is None:
        return verdict
    if result.pending:
        return f"*pending* ({short_groups(result)} seeds)"
    if result.gate is not None:
        return f"**{verdict}** (gate {result.gate + 1})"
    keys = [f"P{i + 1} {part_key(result.parts[i])}" for i in parts]
    return f"**{verdict}**" + (f": {'; '.join(keys)}" if keys else "")


def part_key(p: PartResult) -> str:
    """The number that decides a part: why it is untestable where it was compared against an
    A2C that learned nothing, else its type's key."""
    if p.values.get("unlearned"):
        return "; ".join(
            f"{u['group']} did not learn (final - step 0: {fmt_est(u['gain'])})"
            for u in p.values["unlearned"]
        )
    return KEY[p.kind](p.values)


def part_cell(result: ClaimResult | None, index: int) -> str:
    if result is None:
        return "not run"
    if result.pending:
        return "*pending*"
    if not result.parts:
        return "n/a"
    p = result.parts[index]
    return f"{holds_text(p)}: {part_key(p)}"


def _seeds(study: Any) -> str:
    from mpac.report.runs import seeds_text

    return seeds_text(study.seeds)


def robustness_verdicts(study: Any) -> dict[int, str]:
    """Per claim of the study, one phrase for the verdict table: whether a reading flips it, and
    which, with a pointer to the Robustness section's numbers."""
    labels = {r["id"]: r["label"] for r in study.readings}
    out = {}
    for r in study.rows:
        if r.robust == ROBUST:
            text = f"robust: {r.on_seeds.verdict} under all {r.tested_by} readings that test it"
        elif r.robust == NOT_ROBUST:
            flips = [c for c in r.cells if c.flips]
            text = "not robust: " + "; ".join(
                f"{c.verdict} under {labels[c.reading]}" for c in flips
            )
        else:
            text = r.robust + (f" ({r.why})" if r.why else "")
        out[r.claim] = _cell_text(text + " (Robustness, below)")
    return out


def robustness_section(study: Any, heading: str = "##") -> list[str]:
    """The report's section on the robustness study (:class:`mpac.report.readings.Study`): a
    summary per claim, the claim x reading table, each claim's parts under every reading, and
    the readings."""
    seeds = _seeds(study)
    readings = {r["id"]: r for r in study.readings}
    rows = study.rows
    out = [
        f"{heading} Robustness: the verdicts under other readings of the paper",
        "",
        "Several of our defaults are readings the paper does not state (paper/CHOICES.md). "
        "Each reading below changes one of them and reruns, on Pendulum at the paper's budget, "
        "the variants the claims it re-evaluates read (`sweeps/robustness.yaml`, "
        "`snakemake --cores 2 robustness`; Acrobot's are Fig. 1b's runs there); a group of runs "
        "it does not change (A2C under a reading of M-PAC's multipliers) is the baseline's. A "
        "claim is re-evaluated by the same rules with the reading's groups in place of the "
        "baseline's (the readings: `mpac/report/readings.py`; the study: `study` in "
        "`mpac/report/reproduction.py`), on seeds "
        f"{seeds} for every group, and set against the baseline on the same seeds. A reading "
        "*tests* a claim when it comes out supported or not supported; a reading under which "
        "it is untestable or not testable tests nothing (*tested by*: how many readings tested "
        "it). A reading *flips* a claim when it is supported under one of the two and not "
        "supported under the other; a claim is *robust* when some reading tests it and none "
        "flips it, and *untested* when no reading tests it. The "
        "baseline is shown on every seed of its sweeps too (the verdict above): where the two "
        f"agree in the verdict and in every part, seeds {seeds} suffice for that claim; where "
        "they do not, the study cannot say whether the claim is robust (*undecided*), nor "
        "which reading makes it hold. Five seeds make the paired rules strict: the bootstrap "
        "interval of the median of five differences is their range, so *better* needs all five "
        "seeds to agree. Where a reading reruns A2C (split networks, torque bins), a part "
        "compared against that A2C is *untestable under this reading* when that A2C did not learn "
        "(final against step-0 evaluations, paired by run); its other parts stand, so a claim "
        "can still fail there. A cell gives the verdict "
        "and the numbers that decide it (Pn: the claim's parts, listed below): the parts that "
        "fail, or for a verdict that holds, the parts that fail in the baseline on the same "
        f"seeds. *Pending*: a group it reads has fewer than {MIN_SEEDS} finished seeds (the "
        "seeds finished of those asked for); *not run*: the reading does not re-evaluate the "
        "claim (why: under Readings).",
        "",
        f"| claim | baseline, every seed | baseline, seeds {seeds} | seeds {seeds} suffice "
        "| robust | tested by | holds under |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        suffice = "pending" if r.seeds_suffice is None else "yes" if r.seeds_suffice else "no"
        if r.holds_under:
            holds = ", ".join(readings[i]["label"] for i in r.holds_under)
        elif r.baseline.verdict == SUPPORTED:
            holds = "—"  # nothing to make hold
        elif r.robust in (UNDECIDED, UNTESTED):
            holds = "cannot say"
        else:
            holds = "none so far" if r.robust == PENDING else "no reading"
        robust = f"**{r.robust}**" + (f" ({r.why})" if r.why else "")
        tested = f"{r.tested_by} of {sum(c.verdict != NOT_RUN for c in r.cells)} readings"
        out.append(
            f"| {r.claim} | {r.baseline.verdict} | {r.on_seeds.verdict} | {suffice} "
            f"| {_cell_text(robust)} | {tested} | {_cell_text(holds)} |"
        )
    out += [
        "",
        "| reading | " + " | ".join(f"claim {r.claim}" for r in rows) + " |",
        "|---|" + "---|" * len(rows),
        "| baseline, every seed | "
        + " | ".join(
            _cell_text(verdict_cell(r.baseline, r.baseline.verdict, r.baseline_deciding))
            for r in rows
        )
        + " |",
        f"| baseline, seeds {seeds} | "
        + " | ".join(
            _cell_text(verdict_cell(r.on_seeds, r.on_seeds.verdict, r.on_seeds_deciding))
            for r in rows
        )
        + " |",
    ]
    for i, reading in enumerate(study.readings):
        cells = []
        for r in rows:
            c = r.cells[i]
            text = verdict_cell(c.result, c.verdict, c.deciding)
            cells.append(_cell_text(text + (" — **flips**" if c.flips else "")))
        out.append(f"| {_cell_text(reading['label'])} | " + " | ".join(cells) + " |")
    out.append("")
    for r in rows:
        out += [f"**Claim {r.claim}**, part by part. " + "; ".join(
            f"P{i + 1}: *{text}*" for i, text in enumerate(r.parts)
        ) + ".", ""]  # fmt: skip
        out += [
            "| reading | " + " | ".join(f"P{i + 1}" for i in range(len(r.parts))) + " |",
            "|---|" + "---|" * len(r.parts),
        ]
        lines = [
            ("baseline, every seed", r.baseline),
            (f"baseline, seeds {seeds}", r.on_seeds),
            *((readings[c.reading]["label"], c.result) for c in r.cells if c.result is not None),
        ]
        for label, result in lines:
            cells = [_cell_text(part_cell(result, i)) for i in range(len(r.parts))]
            out.append(f"| {_cell_text(label)} | " + " | ".join(cells) + " |")
        out.append("")
    out += [f"{heading}# Readings", ""]
    for reading in study.readings:
        kept = "".join(
            f" Kept at the baseline: {v}, since {why}." for v, why in reading["kept"].items()
        )
        scope = (
            f" Not re-evaluated: the other claims, since {reading['scope']}."
            if reading["scope"]
            else ""
        )
        if "scope_holds" in reading:  # does the argument for leaving claim 2 out stand?
            scope += {
                None: " That part is not decided yet under this reading.",
                False: " Under this reading that part fails too, so claim 2 cannot hold.",
                True: " Under this reading that part holds, so claim 2 is *undecided* here: "
                "its own runs were not made under it.",
            }[reading["scope_holds"]]
        out.append(
            f"- **{reading['label']}**: {reading['change']}. Why it could flip a verdict: "
            f"{reading['why']}. Overrides: `{' '.join(reading['overrides'])}`; re-evaluates "
            f"claim{'s' if len(reading['claims']) > 1 else ''} "
            f"{', '.join(map(str, reading['claims']))}.{kept}{scope}"
        )  # fmt: skip
    out.append("")
    return out


def robustness_csv(study: Any) -> str:
    """One line per claim and column (the baselines, then each reading)."""
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["claim", "column", "seeds", "verdict", "flips", "robust", "deciding"])
    seeds = _seeds(study)
    for r in study.rows:
        columns = [
            ("baseline", "all", r.baseline, r.baseline.verdict, r.baseline_deciding, None),
            ("baseline", seeds, r.on_seeds, r.on_seeds.verdict, r.on_seeds_deciding, None),
            *((c.reading, seeds, c.result, c.verdict, c.deciding, c.flips) for c in r.cells),
        ]
        for name, on, result, verdict, parts, flips in columns:
            decide = verdict_cell(result, verdict, parts).replace("**", "")
            flipped = "" if flips is None else str(flips).lower()
            writer.writerow([r.claim, name, on, verdict, flipped, r.robust, decide])
    return buffer.getvalue()
