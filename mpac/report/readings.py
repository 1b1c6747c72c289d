"""Alternative readings of the paper, as data: the robustness study of issue 16.

Several of our defaults are readings the paper does not state (``paper/CHOICES.md``). A
:class:`Reading` names one: the ``mpac.train`` overrides that make it, which baseline variants it
changes (``alters``), the claims of :mod:`mpac.report.claims` it re-evaluates, and for each
baseline variant those claims read and it changes, the group of runs that carries it (``runs``:
a variant of ``sweeps/robustness.yaml``, or an existing sweep's, as for Acrobot). A claim is
re-evaluated under a reading by substituting those groups for the baseline's wherever the claim
reads them (:func:`mpac.report.reproduction.substituted`); a baseline group the reading does not
change (A2C under a reading of M-PAC's multipliers) stays as it is, so its runs are reused. A
group the reading changes but has no runs for is either listed in ``kept`` with why (it is then
read at the baseline), or the claim is not re-evaluated under it; ``tests/test_robustness.py``
checks that every re-evaluated claim is covered so, and that the sweep's variants carry each
reading's overrides and nothing else.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mpac.plan.sweeps import Variant
from mpac.report.claims import CLAIMS, Claim, ClaimResult, Group

STUDY = "robustness"  # the sweep (sweeps/robustness.yaml) with the readings' runs
BASE_ENV = "pendulum"  # the env of the claims a reading re-evaluates (Figs. 1a, 1b, 2)
EVERY_VARIANT = ("a2c", "mpac")  # `alters` for a reading that changes A2C as well as M-PAC
NOT_RUN = "not run"  # a cell of a claim the reading does not re-evaluate
ROBUST = "robust"  # some reading tested the claim, and none flips whether it is supported
NOT_ROBUST = "not robust"  # some reading flips it
# every reading that re-evaluates the claim left it untestable or not testable: none tested it
UNTESTED = "untested"
# the study cannot say: its seeds do not reproduce the baseline part by part, or a reading that
# leaves the claim out rests on an argument that its own runs do not bear out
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

    def changes(self, variant: Variant) -> bool:
        """Whether this reading makes ``variant`` (a baseline variant) a different run."""
        return variant.algo in self.alters or any(p in self.alters for p in variant.preferences)

    def substitute(self, group: Group) -> Group:
        """The group that stands in for ``group`` under this reading (itself if none does)."""
        if group.env != BASE_ENV:
            return group
        return dict(self.runs).get(group.variant, group)


def _runs(suffix: str, *variants: str) -> tuple[tuple[str, Group], ...]:
    """Baseline variant ``v`` -> ``<v>-<suffix>`` of the robustness sweep."""
    return tuple((v, Group(STUDY, f"{v}-{suffix}")) for v in variants)


FIG1B = ("a2c", "mpac", "mpac-entropy", "mpac-conserve")  # Fig. 1b's variants (claims 1, 3)
# claims 1, 3 and 6 read M-PAC (all four) (Figs. 1a, 2) and Fig. 1b's M-PAC variants
MPAC_136 = ("mpac", "mpac-entropy", "mpac-conserve", "mpac-all")
# claim 2 reads these of Fig. 1a (its parts: against A2C, and without reference or GAIL)
FIG1A_CLAIM2 = ("a2c", "mpac-all", "mpac-all-no-gail", "mpac-all-no-reference")
# why a reading of M-PAC's updates leaves claim 2 out: the part that decides it is read in claim 6
CLAIM2_BY_CLAIM6 = (
    "claim 2 is not supported on lambda_GAIL ending above lambda_reference, the same measure on "
    "the same runs (M-PAC, all four) as claim 6's part, which this reading re-evaluates: while "
    "that part fails, claim 2 cannot hold under it"
)
NO_DEMOS_AT_BINS = (
    "its demonstrations are recorded at 11 torque bins (one expert per env) and a run refuses "
    "demonstrations of another action count, so M-PAC (all four) keeps 11 bins: Fig. 2's half "
    'of "the entropy lambda stays 0" is read at the baseline'
)

READINGS: tuple[Reading, ...] = (
    Reading(
        "split-unscaled",
        "(a) split networks, reward x1",
        "separate actor and critic networks of the same architecture (as Stable-Baselines3 "
        "builds them), and Pendulum's reward unscaled (ours: one shared trunk, reward x 0.1)",
        "reward x 0.1 was chosen because our shared-trunk A2C did not learn unscaled; with its "
        "own critic, A2C (and so every comparison against it) may learn differently",
        ("env.shared_trunk=false", "env.hparams.reward_scale=1"),
        EVERY_VARIANT,
        (1, 2, 3, 6),
        _runs("split-unscaled", *dict.fromkeys((*FIG1A_CLAIM2, *FIG1B[1:]))),
    ),
    *(
        Reading(
            f"eta{tag}",
            f"(b) conserve eta {eta}",
            f"conserve's Polyak rate eta = {eta} (ours: 0.01)",
            "the slow copy follows the policy at rate eta (a smaller eta: a copy further behind, "
            "a larger KL, a constraint that binds more); at 0.01 lambda_conserve stays near 0, "
            'while the paper says it "shoots up" and is "used throughout"',
            (f"preferences.conserve.eta={eta}",),
            ("conserve",),
            (1, 3, 6),
            _runs(f"eta{tag}", "mpac", "mpac-conserve", "mpac-all"),
            scope=CLAIM2_BY_CLAIM6,
        )
        for eta, tag in (("0.001", "1e-3"), ("0.1", "1e-1"))
    ),
    Reading(
        "nobonus",
        "(c) M-PAC without the entropy bonus",
        "M-PAC without A2C's entropy bonus (algo.entropy_coef=0), the entropy preference as its "
        '"replacement"; A2C keeps its bonus (ours: M-PAC keeps it too). Claim 6\'s yardstick, '
        '"10% of the entropy term A2C adds", stays A2C\'s term (0.1 * H of these runs)',
        "with the bonus, the entropy constraint binds only near a deterministic policy, so its "
        "lambda stays 0 and M-PAC (entropy) is A2C; without it, the preference has work to do",
        ("algo.entropy_coef=0",),
        ("mpac",),
        (1, 3, 6),
        _runs("nobonus", *MPAC_136),
        scope=CLAIM2_BY_CLAIM6,
    ),
    Reading(
        "gail-positive",
        "(d) GAIL violation positive",
        "GAIL's violation -log pi(a|s) * max(A_GAIL, 0), which cannot go negative (ours: the "
        "formula as written, -log pi(a|s) * A_GAIL)",
        "as written, the batch mean is often below the threshold and lambda_GAIL falls back to "
        '0, while the paper\'s "keeps climbing"',
        ("preferences.gail.violation=positive",),
        ("gail",),
        (1, 2, 3, 6),
        _runs("gail-positive", "mpac-all", "mpac-all-no-reference"),
    ),
    Reading(
        "lambda-lr1e-3",
        "(e) lambda lr x10",
        "the multipliers' learning rate 1e-3, ten times the paper's (and our default) 1e-4: a "
        "sensitivity check",
        "at 1e-4 the multipliers move slowly: a constraint can stay violated for many epochs "
        "before its lambda is large enough to hold it",
        ("algo.lambda_lr=1e-3",),
        ("mpac",),
        (1, 3, 6),
        _runs("lambda-lr1e-3", *MPAC_136),
        scope=CLAIM2_BY_CLAIM6,
    ),
    *(
        Reading(
            f"bins{bins}",
            f"(f) {bins} torque bins",
            f"Pendulum's torque in {bins} discrete values (ours: 11)",
            f"the entropy constraint KL(pi || uniform) <= 2 can bind only where log |A| > 2: "
            f"log {bins} = {'1.61, never' if bins == 5 else '3.04, more often than at 11'}",
            (f"env.torque_bins={bins}",),
            EVERY_VARIANT,
            (3,),
            _runs(f"bins{bins}", *FIG1B),
            kept=(("mpac-all", NO_DEMOS_AT_BINS),),
            scope="claims 1, 2 and 6 read M-PAC with demonstrations, which would need an expert "
            "and demonstrations of this bin count (the workflow makes one per env)",
        )
        for bins in (5, 21)
    ),
    Reading(
        "acrobot",
        "(g) Acrobot",
        "Fig. 1b's ablation on Acrobot-v1 (3 actions): the appendix lists the classic-control "
        "hyper-parameters under an Acrobot heading (the runs of sweeps/fig1b_acrobot.yaml)",
        "the appendix may mean the no-demonstration ablation was run on Acrobot; there the "
        "entropy constraint cannot bind (log 3 = 1.10 < 2)",
        ("env=acrobot",),
        EVERY_VARIANT,
        (3,),
        tuple((v, Group("fig1b_acrobot", v, "acrobot")) for v in FIG1B),
        kept=(
            (
                "mpac-all",
                "Fig. 2 is Pendulum's (no demonstrations on Acrobot): its half of \"the entropy "
                'lambda stays 0" is read at the baseline',
            ),
        ),
        scope="claims 1, 2 and 6 read M-PAC with demonstrations, which the paper ran on Pendulum",
    ),
)


# --- what a claim reads ---------------------------------------------------------------------------


def decisive(claim: Claim) -> Claim:
    """The claim with only the facts its parts and gates name (what its verdict reads), and no
    evidence to print."""
    named = {
        getattr(rule, f.name)
        for rule in (*claim.parts, *(gate.rule for gate in claim.gates))
        for f in dataclasses.fields(rule)
        if f.name != "text" and isinstance(getattr(rule, f.name), str)
    }
    facts = {key: m for key, m in claim.facts.items() if key in named}
    return dataclasses.replace(claim, facts=facts, evidence=(), why=())


def swap_groups(value: Any, swap: Callable[[Group], Group]) -> Any:
    """``value`` (a measure, a claim, or a collection of them) with each Group in it swapped."""
    if isinstance(value, Group):
        return swap(value)
    if isinstance(value, tuple):
        return tuple(swap_groups(v, swap) for v in value)
    if isinstance(value, dict):
        return {k: swap_groups(v, swap) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {
            f.name: swap_groups(getattr(value, f.name), swap) for f in dataclasses.fields(value)
        }
        return dataclasses.replace(value, **fields)
    return value


def groups_in(value: Any) -> list[Group]:
    """Every Group in ``value``, in order, each once."""
    found: list[Group] = []
    swap_groups(value, lambda g: found.append(g) or g)
    return list(dict.fromkeys(found))


def studied_artefacts(readings: tuple[Reading, ...] = READINGS) -> list[str]:
    """The sweeps other than the study's whose runs the study reads: the baselines of the claims
    it re-evaluates, and the runs of a reading that come from another sweep (Acrobot's)."""
    numbers = {n for r in readings for n in r.claims}
    found = {
        g.artefact for c in CLAIMS if c.number in numbers for g in groups_in(decisive(c).facts)
    }
    found |= {g.artefact for r in readings for _, g in r.runs}
    return sorted(found - {STUDY})


# --- results (computed by mpac.report.reproduction.study, written to robustness.json) --------


@dataclass
class StudyCell:
    """One claim under one reading."""

    reading: str
    verdict: str  # the claim's verdict under the reading, or NOT_RUN
    # whether the claim is supported under one and not supported under the other (the baseline
    # on the same seeds); None while either is pending, untestable or not testable
    flips: bool | None
    result: ClaimResult | None
    deciding: list[int] = field(default_factory=list)  # the parts that decide it (indices)
    # the A2C groups the reading reruns that did not learn (final against step 0, paired): the
    # parts compared against them are untestable (label, median gain [CI])
    unlearned: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class StudyRow:
    """One claim: its baseline on every seed and on the study's, and its cells."""

    claim: int
    statement: str
    parts: list[str]  # what each part says (P1, P2, ... in the tables)
    baseline: ClaimResult  # every seed of its sweeps: the report's verdict
    on_seeds: ClaimResult  # the study's seeds: what a reading is set against
    baseline_deciding: list[int]
    on_seeds_deciding: list[int]
    cells: list[StudyCell]
    robust: str  # ROBUST, NOT_ROBUST, UNTESTED, UNDECIDED or PENDING
    holds_under: list[str]  # the readings under which a claim the baseline fails holds
    # the study's seeds give the baseline's verdict and every part's state on every seed
    seeds_suffice: bool | None
    # what qualifies ``robust``: what makes it UNDECIDED, or the readings that left it out on an
    # argument their own runs undo
    why: str = ""
    tested_by: int = 0  # readings that re-evaluated it to supported or not supported


@dataclass
class Study:
    seeds: tuple[int, ...]
    readings: list[dict[str, Any]]
    rows: list[StudyRow]
