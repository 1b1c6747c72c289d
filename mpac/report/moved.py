"""Did each verdict move with the rerun (issue 15, part 4)? The verdicts before it beside the
ones computed now, claim by claim and part by part, with the numbers that decided each part.

The verdicts before the rerun are ``paper/claims_before_rerun.json``: the runs committed at the
commit named in its ``made_from`` (made before the seeding scheme and the numerics version),
judged by today's rules (``python -m mpac.report before``, with the rules' digest), so that a
part moves with the runs, never with a change of its rule. It sits outside
``paper/reproduction/``, which the workflow's ``report`` rule owns as a whole (Snakemake empties
it before remaking it).

Both sides are read as JSON (the after side through :func:`mpac.report.reproduction.to_json`),
so they are compared by one code path: per claim its verdict, per gate and part its state
(holds, does not hold, untestable, not reached behind a failed gate, pending) and its deciding
numbers, summarised from the facts the part's declaration names (:func:`deciding`). The
result is written beside the report as ``reproduction/moved.json`` and worded by
:func:`section`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from mpac.report.claims import (
    LAMBDA_NAMES,
    PENDING,
    AleTally,
    AtScale,
    BudgetShare,
    Claim,
    Controls,
    EarlyGain,
    EndsAbove,
    Engaged,
    Expect,
    HeldThroughout,
    LambdaFollows,
    NotWorse,
    StartsAbove,
    StaysZero,
    UsedThroughout,
)
from mpac.report.render import fmt, fmt_est, fmt_p
from mpac.report.runs import OTHER_CODE
from mpac.report.scores import NO_DIFFERENCE
from mpac.report.stats import Estimate

BEFORE = Path("paper/claims_before_rerun.json")

HOLDS, FAILS, UNTESTABLE_STATE, NOT_SHOWN = "holds", "does not hold", "untestable", "not shown"
NOT_REACHED, WAITING, ABSENT = "not reached (a gate failed)", "pending", "not in that report"


def load_before(path: str | Path = BEFORE) -> dict[str, Any] | None:
    """The saved verdicts (``made_from`` and ``claims``), or None without the file."""
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else None


# --- deciding numbers, from a claim's JSON facts ------------------------------------------------


def _est(value: dict[str, Any] | None, digits: int = 3) -> str:
    if value is None:
        return "n/a"
    nan = {k: math.nan if value.get(k) is None else value[k] for k in ("mean", "low", "high")}
    return fmt_est(Estimate(nan["mean"], nan["low"], nan["high"], int(value.get("n") or 0)), digits)


def _compared(c: dict[str, Any]) -> str:
    """A comparison's primary test: paired where it was, else rliable's P(X > Y)."""
    pr = c.get("paired")
    if pr is None:
        return f"{c['relation']}: P(X > Y) = {_est(c['poi'], 2)}"
    if pr["identical"]:
        return f"identical ({pr['same']} of {pr['diff']['n']} seeds)"
    return (
        f"{c['primary_relation']}: median paired difference {_est(pr['diff'])}, "
        f"Wilcoxon p = {fmt_p(math.nan if pr['p'] is None else pr['p'])}"
    )


def _non_inferiority(c: dict[str, Any]) -> str:
    pr = c["paired"]
    if pr is None:
        return f"{c['x']}: unpaired"
    if pr["identical"]:
        return f"{c['x']}: identical, not compared"
    margin = math.nan if pr["margin"] is None else pr["margin"]
    return f"{c['x']}: {_est(pr['diff'])} against a margin of -{fmt(margin)}"


def _rows(facts: dict[str, Any], fact: str, prefs: tuple[str, ...] = ()) -> list[dict[str, Any]]:
    return [r for r in facts[fact]["rows"] if not prefs or r["preference"] in prefs]


def _gap(facts: dict[str, Any], fact: str, window: str) -> str:
    g = facts[fact]
    a, b = LAMBDA_NAMES.get(g["a"], g["a"]), LAMBDA_NAMES.get(g["b"], g["b"])
    return f"{a} - {b} over the {window} 10%: {_est(g['early' if window == 'first' else 'late'])}"


def _iqm_gap(c: dict[str, Any]) -> float:
    x, y = c["x_iqm"]["mean"], c["y_iqm"]["mean"]
    return math.nan if x is None or y is None else x - y


def deciding(part: Any, claim: Claim, result: dict[str, Any]) -> str:
    """The numbers that decided ``part`` (a part or a gate's rule) in one claim's JSON result."""
    facts = result["facts"]
    if isinstance(part, Expect):
        return _compared(facts[part.fact])
    if isinstance(part, NotWorse):
        return "; ".join(_non_inferiority(c) for c in facts[part.fact])
    if isinstance(part, HeldThroughout):
        return ", ".join(
            f"{r['group']} / {r['preference']} {r['within_share']:.0%}"
            for r in _rows(facts, part.fact)
        )
    if isinstance(part, LambdaFollows):
        rows = [r for r in _rows(facts, part.fact) if r["engaged"] and not r.get("same_as")]
        hits, total = sum(r["agree"] for r in rows), sum(r["total"] for r in rows)
        if not total:
            return "no multiplier engaged"
        return f"{hits} of {total} epochs in play ({hits / total:.1%})"
    if isinstance(part, UsedThroughout):
        rows = _rows(facts, part.fact, (part.pref,))
        share = f"{rows[0]['active_share']:.0%}" if rows else "n/a"
        return f"lambda_{part.pref} above 0 in {share} of epochs"
    if isinstance(part, Controls):
        w = facts[part.fact]["prefs"][part.pref]
        ratio = math.nan if w["ratio"] is None else w["ratio"]
        return f"lambda * d peaks at {fmt(ratio)} of the entropy term"
    if isinstance(part, Engaged):
        return "; ".join(
            f"{r['preference']}: engaged in {r['engaged']} of {r['n']} runs, settled in "
            f"{r['settled_runs']} of {r['n']}, within in {r['within_share']:.0%} of epochs"
            for r in _rows(facts, part.fact, part.prefs)
        )
    if isinstance(part, StartsAbove):
        return _gap(facts, part.fact, "first")
    if isinstance(part, EndsAbove):
        return _gap(facts, part.fact, "last")
    if isinstance(part, EarlyGain):
        early, late = facts[part.early], facts[part.late]
        if early.get("paired") and late.get("paired"):
            medians = early["paired"]["diff"]["mean"], late["paired"]["diff"]["mean"]
            gaps = "median paired difference {} early, {} late".format(*map(fmt, medians))
        else:
            gaps = f"IQM gap {fmt(_iqm_gap(early))} early, {fmt(_iqm_gap(late))} late"
        return f"early {_compared(early)}; {gaps}"
    if isinstance(part, StaysZero):
        value = facts[part.fact]["value"]
        return f"the largest logged is {fmt(math.nan if value is None else value)}"
    if isinstance(part, AtScale):
        shares = [
            facts[k]
            for k, m in claim.facts.items()
            if isinstance(m, BudgetShare) and m.artefact == part.artefact
        ]
        found = f"{part.artefact} at {shares[0]['scale']} scale" if shares else part.artefact
        return found + (f", {shares[0]['share']:.2%} of the paper's steps" if shares else "")
    if isinstance(part, AleTally):
        counts: dict[str, int] = {}
        for c in facts[part.fact]:
            counts[c["primary_relation"]] = counts.get(c["primary_relation"], 0) + 1
        tallied = [p for p in result["parts"] if p["kind"] == "AleTally"]
        found = tallied[0]["values"]["found"] if tallied else None
        against = ", ".join(f"{r} on {n}" for r, n in sorted(counts.items()))
        if found is None:
            return f"against our A2C: {against}"
        return ", ".join(f"{o} on {n}" for o, n in found.items()) + f" (against our A2C: {against})"
    return ""


# --- states and the comparison of both sides ------------------------------------------------


def _part_state(part: Any, index: int, result: dict[str, Any]) -> str:
    if result["verdict"] == PENDING:
        return WAITING
    if result["gate"] is not None:
        return NOT_REACHED
    parts = result["parts"]
    if index >= len(parts) or parts[index]["kind"] != type(part).__name__:
        return ABSENT
    p = parts[index]
    if p["holds"]:
        return HOLDS
    if p["untestable"]:
        return UNTESTABLE_STATE
    comparison = p["values"].get("comparison") if p["kind"] == "Expect" else None
    if isinstance(comparison, dict) and comparison.get("primary_relation") == NO_DIFFERENCE:
        return NOT_SHOWN  # as the claim's section words it (render.not_shown)
    return FAILS


def _gate_state(index: int, result: dict[str, Any]) -> str:
    if result["verdict"] == PENDING:
        return WAITING
    gate = result["gate"]
    if gate is None or index < gate:
        return HOLDS
    return FAILS if index == gate else "not reached (an earlier gate failed)"


def _side(state: str, part: Any, claim: Claim, result: dict[str, Any] | None) -> dict[str, str]:
    numbers = ""
    if result is not None and state not in (WAITING, ABSENT):
        try:
            numbers = deciding(part, claim, result)
        except (KeyError, TypeError, IndexError):  # a fact that the other report did not have
            numbers = "n/a"
    return {"state": state, "numbers": numbers}


def _moved(before: str, after: str) -> bool | None:
    """Whether a state moved; None while either side cannot tell (pending, absent)."""
    if WAITING in (before, after) or ABSENT in (before, after):
        return None
    return before != after


def _label(part: Any, index: int, *results: dict[str, Any] | None) -> str:
    """The part's text as a report filled it (either side), else its declared text."""
    for result in results:
        parts = (result or {}).get("parts") or []
        if index < len(parts) and parts[index]["kind"] == type(part).__name__:
            return parts[index]["text"]
    return part.text


def compare_verdicts(
    before: list[dict[str, Any]], after: list[dict[str, Any]], claims: list[Claim]
) -> list[dict[str, Any]]:
    """Per claim: both verdicts, whether it moved, and per gate and part both states with their
    deciding numbers. ``before`` and ``after`` are claims.json lists."""
    by_number = {c["number"]: c for c in before}
    out = []
    for claim, now in zip(claims, after, strict=True):
        then = by_number.get(claim.number)
        rows = []
        for i, gate in enumerate(claim.gates):
            b = _gate_state(i, then) if then else ABSENT
            a = _gate_state(i, now)
            rows.append(
                {
                    "part": f"gate: {gate.rule.text}",
                    "before": _side(b, gate.rule, claim, then),
                    "after": _side(a, gate.rule, claim, now),
                    "moved": _moved(b, a),
                }
            )
        for i, part in enumerate(claim.parts):
            b = _part_state(part, i, then) if then else ABSENT
            a = _part_state(part, i, now)
            rows.append(
                {
                    "part": _label(part, i, now, then),
                    "before": _side(b, part, claim, then),
                    "after": _side(a, part, claim, now),
                    "moved": _moved(b, a),
                }
            )
        verdict_before = then["verdict"] if then else None
        moved = (
            None
            if then is None or PENDING in (verdict_before, now["verdict"])
            else verdict_before != now["verdict"]
        )
        out.append(
            {
                "number": claim.number,
                "before": verdict_before,
                "after": now["verdict"],
                "moved": moved,
                "parts": rows,
            }
        )
    return out


def identities_read(runsets: dict[str, dict[Any, Any]]) -> dict[str, Any]:
    """What the report read: how many runs, and how many it left out as made by other code
    than the current checkout's (a run shared by artefacts counts once)."""
    groups = [g for by_group in runsets.values() for g in by_group.values()]
    read = {r.path for g in groups for r in g.runs.values()}
    left_out = {
        (g.env, g.variant.id, seed)
        for g in groups
        for seed, why in g.stale.items()
        if why.startswith(OTHER_CODE)
    }
    return {"read": len(read), "left_out": len(left_out)}


def _moved_text(moved: bool | None) -> str:
    return "not yet known" if moved is None else "**moved**" if moved else "no"


def _cell(side: dict[str, str]) -> str:
    numbers = f" ({side['numbers']})" if side["numbers"] else ""
    return f"{side['state']}{numbers}".replace("|", "/")


def before_text(made_from: dict[str, Any], rules: str | None) -> str:
    """Where *before* came from, and whether today's rules judged it (so that a part that moved
    moved with the runs, not with its rule)."""
    if "rules" not in made_from:  # saved as that commit's report wrote it, by its own rules
        return (
            f"which is {made_from['file']} at commit {made_from['commit'][:7]}, judged by the "
            "rules of that commit: a part whose rule changed since may move with its rule"
        )
    same = made_from["rules"] == rules
    return (
        f"{made_from['file']} (`{made_from['command']}`), by the rules of digest "
        f"{made_from['rules']}"
        + (
            ", today's: a part that moved, moved with the runs"
            if same
            else f", not today's ({rules}): remake the file with that command so that a part "
            "that moved, moved with the runs and not with its rule"
        )
    )


def section(
    compared: list[dict[str, Any]],
    made_from: dict[str, Any],
    read: dict[str, Any],
    rules: str | None = None,
) -> str:
    """The report's section on whether each verdict moved, as Markdown; ``rules``: the digest of
    the current verdict rules, against the one *before* was judged by."""
    runs = read["read"]
    status = f"the report reads {runs} runs, each of the identity the current code computes"
    if read["left_out"]:
        status += (
            f" and leaves out {read['left_out']} runs made by other code, so a claim that reads "
            "a group not rerun yet is pending"
        )
    else:
        status += " and no others"
    done = not read["left_out"]
    lines = [
        "## Did the verdicts move with the rerun? (issue 15)",
        "",
        f"The committed runs {'were' if done else 'are being'} remade on independent seeds "
        "(mpac/seeding.py). *Before*: the verdicts saved in "
        "paper/claims_before_rerun.json, "
        f"{before_text(made_from, rules)}. *After*: this report's: {status}. Each part shows "
        "its state and, in brackets, the numbers that decided it.",
        "",
        "| claim | before | after | moved |",
        "|---|---|---|---|",
        *(
            f"| {c['number']} | {c['before'] or 'n/a'} | {c['after']} | {_moved_text(c['moved'])} |"
            for c in compared
        ),
        "",
    ]
    for c in compared:
        if not c["parts"]:
            continue
        lines += [
            f"Claim {c['number']}, part by part:",
            "",
            "| part | before | after | moved |",
            "|---|---|---|---|",
            *(
                f"| {r['part']} | {_cell(r['before'])} | {_cell(r['after'])} "
                f"| {_moved_text(r['moved'])} |"
                for r in c["parts"]
            ),
            "",
        ]
    return "\n".join(lines)
