"""The declarations the claims (``claims.yaml``) are made of: **measures** read runs and give
numbers (a claim names each by a key, its *fact*); **checks** read facts and give rows in a state
of :data:`SCALE`; a **part** quotes one statement and names its checks (one that is ``ours`` never
decides the verdict); a failing **gate** leaves a claim not tested, a failing **caveat** lowers its
confidence. :mod:`.verdicts` computes them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml
from omegaconf import OmegaConf

REPRODUCED, PARTLY, CONTRADICTED = "reproduced", "partly reproduced", "contradicted"
INCONCLUSIVE, NOT_TESTED, PENDING = "inconclusive", "not tested at this budget", "pending"
SCALE = (REPRODUCED, PARTLY, CONTRADICTED, INCONCLUSIVE, NOT_TESTED)

CONSTRAINT_TOLERANCE = 0.10  # a constraint is met when its value <= threshold * 1.10
MIN_SHARE = 0.9  # share of epochs a lambda must move as its rule says, or be above 0 throughout
# a multiplier "acted" when its term lambda * d reached this share of the policy's entropy term
# (entropy_coef * H, which A2C already adds) in some epoch; an order of magnitude below, lambda
# weighs too little to steer the policy
MIN_WEIGHT = 0.1
EARLY = 0.1  # "near the beginning": the first tenth of training
LAMBDA_LR = float(OmegaConf.load(files("mpac") / "conf" / "algo" / "mpac.yaml").lambda_lr)

# --- measures: each reads runs and gives numbers ------------------------------------------------


@dataclass(frozen=True)
class Group:
    """The runs (seeds) of one variant of one artefact's sweep, on one env."""

    artefact: str
    variant: str
    env: str = "pendulum"


@dataclass(frozen=True)
class Compare:
    """X against Y on one score (worded by ``score_text`` in ``templates/report.md.j2``); without
    Y, X's final evaluations against the same runs' step-0 ones (did X learn at all)."""

    x: Group
    y: Group | None = None
    score: str = "area_all"
    x_name: str = ""
    y_name: str = ""


@dataclass(frozen=True)
class Compares:
    rows: tuple[Compare, ...]


class Aside(Compares):
    """Comparisons on another env, pending on their own (never making the claim pending)."""


@dataclass(frozen=True)
class EachEnv:
    """One comparison of variants ``x`` and ``y`` per env of an artefact (``{env}`` in a name)."""

    artefact: str
    x: str
    y: str | None = None
    score: str = "final_score"
    x_name: str = ""
    y_name: str = ""


@dataclass(frozen=True)
class Constraints:
    """Per group and preference (``prefs``, or all): the constraint over training and at its end."""

    groups: tuple[Group, ...]
    tolerance: float = CONSTRAINT_TOLERANCE
    prefs: tuple[str, ...] = ()


@dataclass(frozen=True)
class LambdaWeight:
    """Per preference: lambda * d (seed means) against the entropy term entropy_coef * H."""

    group: Group
    prefs: tuple[str, ...]
    entropy_coef: float = 0.1  # the paper's A2C entropy factor (and our config's)


@dataclass(frozen=True)
class LambdaGaps:
    """lambda_a - lambda_b over the first and last 10% of evaluations, and each one's path."""

    group: Group
    a: str
    b: str


@dataclass(frozen=True)
class LargestLambda:
    groups: tuple[Group, ...]
    pref: str


@dataclass(frozen=True)
class ExpertBeside:
    """The expert behind an env's demonstrations, beside the final-evaluation IQM of a group."""

    env: str
    artefact: str
    group: Group


@dataclass(frozen=True)
class EntropyBound:
    """Per env: the entropy threshold of ``variant``'s config against log |A|."""

    artefact: str
    variant: str


@dataclass(frozen=True)
class PublishedTally:
    """The paper's own Table 1: M-PAC against the better of its A2C and PPO columns."""


# --- checks: each reads facts and gives rows in a state of SCALE --------------------------------


@dataclass(frozen=True)
class OnFact:
    fact: str


@dataclass(frozen=True)
class Faster:
    """X better than Y, paired; no detectable difference contradicts only when the interval rules
    out a gain as large as the margin. Identical arms, or a preference whose lambda * d never
    reached MIN_WEIGHT (``acted``: per fact, its LambdaWeight fact or ""), are inconclusive."""

    facts: tuple[str, ...]
    acted: tuple[str, ...] = ()


class NotWorse(OnFact):
    """Non-inferiority: the interval of the median paired difference above minus the margin."""


class Respected(OnFact):
    """Each constraint settles within threshold (+ tolerance) and is met at the end in a majority
    of runs; contradicted where the final value's interval lies above it."""


class Follows(OnFact):
    """Lambda moved as projected gradient ascent says in MIN_SHARE of the epochs in play."""


@dataclass(frozen=True)
class EarlyGain:
    """X better than Y early, and by more early than late."""

    early: str
    late: str


class EndsAbove(OnFact):
    """lambda_a above lambda_b over the last 10% (the interval of their gap above 0)."""


class Climbs(OnFact):
    """lambda_a over the last 10% above its own first 10% (interval above 0)."""


@dataclass(frozen=True)
class UsedEarly(OnFact):
    """lambda_b above lambda_a over the first 10%, and b's lambda * d (the LambdaWeight
    ``weight``) peaks in the first tenth of training."""

    weight: str


@dataclass(frozen=True)
class UsedThroughout(OnFact):
    """``pref``'s lambda above 0 in MIN_SHARE of epochs; inconclusive where it never acted."""

    pref: str
    weight: str


@dataclass(frozen=True)
class Controls:
    """``pref``'s lambda * d reaches MIN_WEIGHT of the entropy term and its constraint is then
    under control (as :class:`Respected`); inconclusive where it never acted."""

    weight: str
    pref: str
    constraints: str


@dataclass(frozen=True)
class UnderControl(OnFact):
    """The constraints ``prefs`` settle and are met at the end (as :class:`Respected`)."""

    prefs: tuple[str, ...]


class StaysZero(OnFact):
    """The LargestLambda ``fact`` is 0: the multiplier never left 0."""


@dataclass(frozen=True)
class AtScale:
    """The artefact was run at the paper's budget."""

    artefact: str
    scale: str = "paper"


@dataclass(frozen=True)
class AleTally(OnFact):
    """Per game M-PAC beats, ties or loses against both our A2C and the paper's PPO; the counts
    must be the paper's."""

    artefact: str
    variant: str
    expected: tuple[tuple[str, int], ...]


Check = (
    Faster | NotWorse | Respected | Follows | EarlyGain | EndsAbove | Climbs | UsedEarly
    | UsedThroughout | Controls | UnderControl | StaysZero | AtScale | AleTally
)  # fmt: skip


@dataclass(frozen=True)
class Part:
    """One statement of the paper (``quote``, at ``where``) and what we test of it (``test``)."""

    quote: str
    where: str
    test: str
    checks: tuple[Check, ...]
    ours: bool = False  # a reading beyond the paper: shown, never deciding the verdict


@dataclass(frozen=True)
class Claim:
    number: int
    title: str
    artefact: str  # the artefact whose budget and seeds the first screen states
    tested: str  # what we tested, in a few words (the first screen)
    facts: dict[str, Any]
    parts: tuple[Part, ...]
    figures: tuple[str, ...]
    gates: tuple[Check, ...] = ()
    caveats: tuple[Check, ...] = ()
    rule_change: str = ""  # what moved its verdict since the previous rules (the appendix)


# --- results ------------------------------------------------------------------------------------


@dataclass
class ClaimResult:
    number: int
    title: str
    verdict: str
    facts: dict[str, Any]
    parts: list[dict[str, Any]] = field(default_factory=list)
    pending: list[dict[str, Any]] = field(default_factory=list)
    gate: int | None = None
    confidence: str = ""
    caveats: list[dict[str, Any]] = field(default_factory=list)


def swap_groups(value: Any, swap: Callable[[Group], Group]) -> Any:
    """``value`` (a measure, a claim, or a collection of them) with each Group in it swapped."""
    if isinstance(value, Group):
        return swap(value)
    if isinstance(value, tuple):
        return tuple(swap_groups(v, swap) for v in value)
    if isinstance(value, dict):
        return {k: swap_groups(v, swap) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: swap_groups(getattr(value, f.name), swap)
                  for f in dataclasses.fields(value)}  # fmt: skip
        return dataclasses.replace(value, **fields)
    return value


def groups_in(value: Any) -> list[Group]:
    """Every Group in ``value``, in order, each once."""
    found: list[Group] = []
    swap_groups(value, lambda g: found.append(g) or g)
    return list(dict.fromkeys(found))


# --- the claims, declared in claims.yaml ------------------------------------------------------


def declared(kind: type, found: dict[str, Any]) -> Any:
    """A ``kind`` from a YAML mapping: lists as tuples, ``artefact/variant[/env]`` (Pendulum when
    no env is named) as a Group, mappings of pairs (``expected``, a reading's ``runs`` and
    ``kept``) as tuples of pairs, ``parts`` as Parts."""

    def value(key: str, v: Any) -> Any:
        if key == "parts":
            return tuple(declared(Part, part) for part in v)
        if key == "runs":
            return tuple((variant, Group(*g.split("/"))) for variant, g in v.items())
        if key in ("expected", "kept"):
            return tuple(v.items())
        if isinstance(v, list):
            return tuple(value(key, item) for item in v)
        if key in ("x", "y", "group", "groups") and isinstance(v, str) and "/" in v:
            return Group(*v.split("/"))
        return v

    return kind(**{k: value(k, v) for k, v in found.items()})


def load_declared(path: Path, kind: type) -> tuple[Any, ...]:
    """Each mapping of the YAML list at ``path`` as a ``kind``; ``!Name`` tags the measures and
    checks of this module."""
    return tuple(declared(kind, found) for found in yaml.load(path.read_text(), Loader))


class Loader(yaml.SafeLoader):
    def construct_declared(self, node: yaml.MappingNode) -> Any:
        return declared(DECLARATIONS[node.tag[1:]], self.construct_mapping(node, deep=True))


MEASURES = (Compare, Compares, EachEnv, Constraints, LambdaWeight, LambdaGaps, LargestLambda,
            ExpertBeside, Aside, EntropyBound, PublishedTally)  # fmt: skip
DECLARATIONS = {kind.__name__: kind for kind in (*MEASURES, *Check.__args__)}
for _name in DECLARATIONS:
    Loader.add_constructor(f"!{_name}", Loader.construct_declared)

CLAIMS: tuple[Claim, ...] = load_declared(Path(__file__).with_name("claims.yaml"), Claim)
