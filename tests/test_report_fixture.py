"""Nothing computed changes by accident: every measure that the report computed before its rules
and layout were rewritten (``paper/claims_previous_rules.json``, the claims, and
``tests/fixtures/robustness_previous_rules.json``, the robustness study) and that the report still
computes has the same value, leaf for leaf, in today's ``paper/reproduction/*.json``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
BEFORE_CLAIMS = ROOT / "paper" / "claims_previous_rules.json"
BEFORE_STUDY = ROOT / "tests" / "fixtures" / "robustness_previous_rules.json"
NOW = ROOT / "paper" / "reproduction"
BEFORE_REMAKE = ROOT / "paper" / "claims_before_remake.json"  # the claims before runs were remade
# claims reading runs remade since (conserve's KL in fp32): Fig. 3's (with its expert and
# demonstrations) and Table 1's M-PAC runs
REMADE = {4, 5}


def leaves(value: Any, path: tuple = ()) -> dict[tuple, Any]:
    """Every scalar in ``value`` by its path of keys and list indices."""
    if isinstance(value, dict):
        return {k: v for key, item in value.items() for k, v in leaves(item, (*path, key)).items()}
    if isinstance(value, list):
        return {k: v for i, item in enumerate(value) for k, v in leaves(item, (*path, i)).items()}
    return {path: value}


def differences(before: Any, now: Any) -> tuple[int, list[str]]:
    """(how many leaves both have, the ones whose values differ)."""
    old, new = leaves(before), leaves(now)
    shared = sorted(set(old) & set(new), key=str)
    bad = []
    for key in shared:
        a, b = old[key], new[key]
        same = (
            math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
            if isinstance(a, int | float) and isinstance(b, int | float) and not isinstance(a, bool)
            else a == b
        )
        if not same:
            bad.append(f"{'/'.join(map(str, key))}: {a!r} -> {b!r}")
    return len(shared), bad


def facts_by_claim(claims: list[dict]) -> dict[int, dict]:
    return {c["number"]: c["facts"] for c in claims}


def compared(before: dict[int, dict], now: dict[int, dict], skip=()) -> tuple[int, list[str]]:
    total, bad = 0, []
    for number, facts in before.items():
        if number in skip:
            continue
        for key in set(facts) & set(now.get(number, {})):
            n, diff = differences(facts[key], now[number][key])
            total += n
            bad += [f"claim {number} {key}/{d}" for d in diff]
    return total, bad


def test_every_measure_the_claims_computed_before_is_unchanged():
    """On the runs the earlier rules judged (``paper/claims_before_remake.json``: today's code
    on them), every claim; on today's runs, the claims that read no remade run."""
    before = facts_by_claim(json.loads(BEFORE_CLAIMS.read_text()))
    on_those_runs = facts_by_claim(json.loads(BEFORE_REMAKE.read_text()))
    now = facts_by_claim(json.loads((NOW / "claims.json").read_text()))
    total, bad = compared(before, on_those_runs)
    assert not bad, "\n".join(bad[:20])
    assert total > 1000  # the comparison covers the measures, not a handful of leaves
    total, bad = compared(before, now, skip=REMADE)
    assert not bad, "\n".join(bad[:20])
    assert total > 500


def study_facts(study: dict) -> dict[tuple, dict]:
    """The facts of every computed result of the study, by (claim, reading or baseline)."""
    out = {}
    for row in study["rows"]:
        out[(row["claim"], "baseline")] = row["baseline"]["facts"]
        out[(row["claim"], "on seeds")] = row["on_seeds"]["facts"]
        for cell in row["cells"]:
            if cell["result"] is not None:
                out[(row["claim"], cell["reading"])] = cell["result"]["facts"]
    return out


@pytest.mark.skipif(not (NOW / "robustness.json").exists(), reason="no robustness study")
def test_every_measure_the_robustness_study_computed_before_is_unchanged():
    before = study_facts(json.loads(BEFORE_STUDY.read_text()))
    now = study_facts(json.loads((NOW / "robustness.json").read_text()))
    total, bad = 0, []
    for key, facts in before.items():
        for fact in set(facts) & set(now.get(key, {})):
            n, diff = differences(facts[fact], now[key][fact])
            total += n
            bad += [f"{key} {fact}/{d}" for d in diff]
    assert not bad, "\n".join(bad[:20])
    assert total > 4000


def test_a_changed_value_is_found():
    """The comparison itself can fail: one number moved in the fourth digit is named."""
    before = {"a": [{"mean": 1.0, "n": 10}], "b": "better"}
    n, bad = differences(before, {"a": [{"mean": 1.0001, "n": 10}], "b": "better", "c": 3})
    assert n == 3 and bad == ["a/0/mean: 1.0 -> 1.0001"]
