"""The paper's claims as data: each part quotes one statement of the paper with where it stands,
and names the checks that judge it; no prose beyond the quotes and what each check tests.

- a **measure** (``Compare``, ``Constraints``, ``LambdaGaps``, ...) reads runs and gives numbers;
  a claim names it by a key (its *fact*);
- a **check** (``Faster``, ``Respected``, ...) reads facts and gives rows, each in one state of the
  verdict scale (:data:`SCALE`);
- a **part** is one quoted statement and its checks; a part that is ``ours`` reads beyond the
  paper and never decides the paper's verdict;
- a **gate** is a check whose failure leaves the claim *not tested at this budget*; a **caveat**
  is a check whose failure lowers the verdict's confidence.

:mod:`mpac.report.verdicts` computes them (one function per measure and per check).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.resources import files
from typing import Any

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

# --- measures -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Group:
    """The runs (seeds) of one variant of one artefact's sweep, on one env."""

    artefact: str
    variant: str
    env: str = "pendulum"


@dataclass(frozen=True)
class Compare:
    """X against Y on one score (:data:`mpac.report.scores.SCORE_TEXT`); without Y, X's final
    evaluations against the same runs' step-0 ones (did X learn at all)."""

    x: Group
    y: Group | None = None
    score: str = "area_all"
    x_name: str = ""
    y_name: str = ""


@dataclass(frozen=True)
class Compares:
    rows: tuple[Compare, ...]


@dataclass(frozen=True)
class EachEnv:
    """One comparison per env of an artefact; ``{env}`` in a name is the env."""

    artefact: str
    x: str
    y: str | None = None
    score: str = "final_score"
    x_name: str = ""
    y_name: str = ""


@dataclass(frozen=True)
class Constraints:
    """Per group and preference: the constraint over training and at its end, and lambda."""

    groups: tuple[Group, ...]
    tolerance: float = CONSTRAINT_TOLERANCE
    prefs: tuple[str, ...] = ()  # only these (all of each group's when empty)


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
class Aside:
    """Comparisons on another env, pending on their own (never making the claim pending)."""

    rows: tuple[Compare, ...]


@dataclass(frozen=True)
class EntropyBound:
    """Per env: the entropy threshold of ``variant``'s config against log |A|."""

    artefact: str
    variant: str


@dataclass(frozen=True)
class PublishedTally:
    """The paper's own Table 1: M-PAC against the better of its A2C and PPO columns."""


# --- checks: each gives rows in a state of SCALE ------------------------------------------------


@dataclass(frozen=True)
class Faster:
    """X better than Y, paired: better reproduces, worse contradicts; no detectable difference
    contradicts only when the interval rules out a gain as large as the margin. Identical arms,
    or a preference whose lambda * d never reached MIN_WEIGHT (``acted``: a LambdaWeight fact),
    are inconclusive: the mechanism never acted."""

    facts: tuple[str, ...]
    acted: tuple[str, ...] = ()  # per fact, its LambdaWeight fact ("" for none)


@dataclass(frozen=True)
class NotWorse:
    """Non-inferiority: the interval of the median paired difference above minus the margin."""

    fact: str


@dataclass(frozen=True)
class Respected:
    """Each constraint settles within threshold (+ tolerance) and is met at the end of training
    in a majority of runs; contradicted where the final value's interval lies above it. The
    transient (share of epochs within, epoch it settles from) is reported beside."""

    fact: str


@dataclass(frozen=True)
class Follows:
    """Lambda moved as projected gradient ascent says in MIN_SHARE of the epochs in play."""

    fact: str


@dataclass(frozen=True)
class EarlyGain:
    """X better than Y early, and by more early than late."""

    early: str
    late: str


@dataclass(frozen=True)
class EndsAbove:
    """lambda_a above lambda_b over the last 10% (the interval of their gap above 0)."""

    fact: str


@dataclass(frozen=True)
class Climbs:
    """lambda_a over the last 10% above its own first 10% (interval above 0)."""

    fact: str


@dataclass(frozen=True)
class UsedEarly:
    """lambda_b above lambda_a over the first 10%, and b's term lambda * d peaks in the first
    tenth of training (LambdaWeight ``weight``)."""

    fact: str
    weight: str


@dataclass(frozen=True)
class UsedThroughout:
    """``pref``'s lambda above 0 in MIN_SHARE of epochs; inconclusive where it never acted."""

    fact: str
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
class UnderControl:
    """The constraints ``prefs`` settle and are met at the end (as :class:`Respected`)."""

    fact: str
    prefs: tuple[str, ...]


@dataclass(frozen=True)
class StaysZero:
    """The LargestLambda ``fact`` is 0: the multiplier never left 0."""

    fact: str


@dataclass(frozen=True)
class AtScale:
    """The artefact was run at the paper's budget."""

    artefact: str
    scale: str = "paper"


@dataclass(frozen=True)
class AleTally:
    """Per game M-PAC beats, ties or loses against both our A2C and the paper's PPO; the counts
    must be the paper's."""

    fact: str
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
    # what moved its verdict since the previous rules (the appendix), "" when none did
    rule_change: str = ""


# --- results ------------------------------------------------------------------------------------


@dataclass
class Compared:
    """A computed comparison with the seeds of each side, and its paired test where the groups
    share seeds (then the primary one)."""

    comparison: Any  # mpac.report.scores.Comparison
    n: tuple[int, int]
    paired: Any = None  # mpac.report.scores.Paired

    @property
    def relation(self) -> str:
        return self.paired.relation if self.paired is not None else self.comparison.relation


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


# --- the claims ---------------------------------------------------------------------------------


def _g(artefact: str, variant: str, env: str = "pendulum") -> Group:
    return Group(artefact, variant, env)


FIG1A_ALL, FIG1A_A2C, FIG1B_A2C = _g("fig1a", "mpac-all"), _g("fig1a", "a2c"), _g("fig1b", "a2c")
FIG1B_VARIANTS = ("mpac", "mpac-entropy", "mpac-conserve")
FIG1B_OURS = tuple(_g("fig1b", v) for v in FIG1B_VARIANTS)
PACMAN_BASE, PACMAN_DEMOS = _g("fig3", "mpac", "ms_pacman"), _g("fig3", "mpac-all", "ms_pacman")
FIG2 = _g("fig2", "mpac-all")
NO_REF, NO_GAIL = _g("fig1a", "mpac-all-no-reference"), _g("fig1a", "mpac-all-no-gail")
SEC51 = "Section 5.1 (Pendulum)"


def ACROBOT(variant: str) -> Group:  # noqa: N802 (a group factory, named as the groups above)
    return _g("fig1b_acrobot", variant, "acrobot")

CLAIMS: tuple[Claim, ...] = (
    Claim(
        1,
        "Constraints are respected",
        "fig1a",
        "each constraint after it settles and at the end of training; lambda's direction",
        facts={
            "constraints": Constraints((FIG1A_ALL, *FIG1B_OURS)),
            "reward": Compares(
                (
                    Compare(FIG1A_ALL, FIG1A_A2C, "area_last10"),
                    *(Compare(g, FIG1B_A2C, "area_last10") for g in FIG1B_OURS),
                )
            ),
        },
        parts=(
            Part(
                "Experiments in Atari and Pendulum verify that constraints are being respected",
                "Abstract",
                "every constraint of Figs. 1a and 1b settles within its threshold + 10% and is "
                "met at the end in most runs (Atari: claim 4)",
                (Respected("constraints"),),
            ),
            Part(
                "the lambda_k weight is increased if the preference is violated beyond our "
                "threshold. It decreases to 0 if the preference metric stays within that "
                "threshold.",
                "Section 3 (Multi-Preference Actor Critic)",
                "lambda rises in epochs whose constraint is violated and falls otherwise, in "
                "90% of the epochs where it is in play",
                (Follows("constraints"),),
            ),
            Part(
                "",
                "",
                "reward is not given up for the constraints: no M-PAC arm worse than A2C by "
                "more than the margin (mean of the last 10% of evaluations)",
                (NotWorse("reward"),),
                ours=True,
            ),
        ),
        figures=("constraints",),
        rule_change="constraints are judged after they settle and at the end of training, not "
        "by the share of all epochs within threshold, which counted the transient while lambda "
        "climbs from 0; one constraint failing makes the claim partly reproduced",
    ),
    Claim(
        2,
        "Demonstrations speed learning on Pendulum",
        "fig1a",
        "area under the curve against A2C, paired by seed; the gain early and late",
        facts={
            "faster": Compare(FIG1A_ALL, FIG1A_A2C),
            "bc_only": Compare(NO_GAIL, FIG1A_A2C),
            "gail_only": Compare(NO_REF, FIG1A_A2C),
            "no_ref_early": Compare(FIG1A_ALL, NO_REF, "area_early"),
            "no_ref_late": Compare(FIG1A_ALL, NO_REF, "area_late"),
        },
        parts=(
            Part(
                "with enough data, both GAIL and Behavior Cloning can provide enough guidance "
                "for the agent to explore and reach the optimal behavior faster than A2C.",
                SEC51,
                "M-PAC with both, with BC only and with GAIL only learn faster than A2C",
                (Faster(("faster", "bc_only", "gail_only")),),
            ),
            Part(
                "Learning from a reference policy directly is very beneficial initially, while "
                "GAIL provides a more indirect exploration signal due to its adversarial "
                "learning procedure.",
                SEC51,
                "removing the reference slows the first third of learning, by more than the "
                "last third",
                (EarlyGain("no_ref_early", "no_ref_late"),),
            ),
        ),
        figures=("fig1a",),
        rule_change="the sentence on lambda_GAIL overtaking lambda_reference belongs to Fig. "
        "2's paragraph and is judged once, in claim 6",
    ),
    Claim(
        3,
        "Entropy and conserve speed learning on Pendulum",
        "fig1b",
        "area under the curve against A2C, paired by seed; whether each preference acted",
        facts={
            "ec": Compare(FIG1B_OURS[0], FIG1B_A2C),
            "e": Compare(FIG1B_OURS[1], FIG1B_A2C),
            "c": Compare(FIG1B_OURS[2], FIG1B_A2C),
            # the two arms that differ only by the entropy preference: identical when it never binds
            "twins": Compare(FIG1B_OURS[0], FIG1B_OURS[2]),
            "weight_ec": LambdaWeight(FIG1B_OURS[0], ("entropy", "conserve")),
            "weight_e": LambdaWeight(FIG1B_OURS[1], ("entropy",)),
            "weight_c": LambdaWeight(FIG1B_OURS[2], ("conserve",)),
            "largest_fig1b": LargestLambda(FIG1B_OURS[:2], "entropy"),
            "bound": EntropyBound("fig1b", "mpac-entropy"),
            "acrobot": Aside(tuple(Compare(ACROBOT(v), ACROBOT("a2c")) for v in FIG1B_VARIANTS)),
            "acrobot_bound": EntropyBound("fig1b_acrobot", "mpac-entropy"),
        },
        parts=(
            Part(
                "Both these preferences individually and in tandem help the policy learn "
                "faster than A2C.",
                SEC51,
                "M-PAC with entropy + conserve, entropy only and conserve only learn faster "
                "than A2C, where the preference acted (lambda * d >= 10% of the entropy term)",
                (Faster(("ec", "e", "c"), ("weight_ec", "weight_e", "weight_c")),),
            ),
            Part(
                "",
                "",
                "the same ablation on Acrobot, where the appendix's classic-control settings "
                "stand under an Acrobot heading",
                (Faster(("acrobot",)),),
                ours=True,
            ),
        ),
        figures=("fig1b", "weights_fig1b", "fig1b_acrobot"),
        rule_change="a null with a wide interval, or a preference whose lambda * d never "
        "reached 10% of the entropy term, is inconclusive, not a failure; the entropy lambda "
        "staying 0 is Fig. 2's sentence, judged in claim 6",
    ),
    Claim(
        4,
        "Demonstrations speed learning on Ms. Pac-Man",
        "fig3",
        "area under the curve, with against without demonstrations, paired by seed",
        facts={
            "speed": Compare(PACMAN_DEMOS, PACMAN_BASE),
            "check": Compare(PACMAN_BASE, score="final_score"),
            "expert": ExpertBeside("ms_pacman", "fig3", PACMAN_BASE),
            "constraints": Constraints((PACMAN_DEMOS,), prefs=("reference", "gail")),
        },
        parts=(
            Part(
                "As expected, M-PAC derives clear benefits from preferences that use "
                "demonstrations in the form of accelerated policy learning.",
                "Section 5.2 (Using Human Demonstrations)",
                "M-PAC with demonstrations learns faster than M-PAC without",
                (Faster(("speed",)),),
            ),
        ),
        figures=("fig3",),
        gates=(Faster(("check",)),),  # M-PAC without demonstrations learned at this budget
        caveats=(UnderControl("constraints", ("reference", "gail")),),
        rule_change="demonstration constraints that are not yet under control lower the "
        "verdict's confidence instead of leaving the claim untested",
    ),
    Claim(
        5,
        "Table 1: M-PAC against A2C and PPO on seven games",
        "table1",
        "final scores on 7 games against our A2C and the paper's PPO",
        facts={
            "published": PublishedTally(),
            "games": EachEnv("table1", "mpac", "a2c", "final_score", "M-PAC, {env}", "A2C, {env}"),
            "a2c_learned": EachEnv("table1", "a2c", x_name="A2C, {env}"),
            "entropy": EntropyBound("table1", "mpac"),
        },
        parts=(
            Part(
                "Using only conservative updates and entropy regularization, M-PAC outperforms "
                "A2C and PPO on three games, ties on one, and performs worse on three.",
                "Table 1 caption",
                "per game, M-PAC beats, ties or loses against both our A2C and the paper's PPO",
                (AleTally("games", "table1", "mpac", (("beats", 3), ("ties", 1), ("loses", 3))),),
            ),
            Part(
                "M-PAC is competitive with PPO and A2C across a variety of games.",
                "Section 5.3 (Without Demonstrations)",
                "no game where M-PAC is worse than our A2C by more than the margin",
                (NotWorse("games"),),
            ),
        ),
        figures=("fig4",),
        gates=(AtScale("table1"),),
    ),
    Claim(
        6,
        "Fig. 2: how the multipliers move",
        "fig2",
        "lambda and lambda * d of each preference of M-PAC (all four) over training",
        facts={
            "lambdas": Constraints((FIG2,)),
            "weight": LambdaWeight(FIG2, ("reference", "conserve")),
            "gaps": LambdaGaps(FIG2, "gail", "reference"),
            "largest": LargestLambda((FIG2,), "entropy"),
        },
        parts=(
            Part(
                "the lambda associated with behavior cloned reference policy preference (BC) "
                "and conservative update preference (conserve) shoots up to a value where it "
                "can control these values according to the threshold we set.",
                SEC51,
                "lambda * d reaches 10% of the entropy term and the constraint then settles and "
                "is met at the end, for BC and for conserve",
                tuple(Controls("weight", pref, "lambdas") for pref in ("reference", "conserve")),
            ),
            Part(
                "lambda associated with the GAIL advantages keeps climbing steadily as the "
                "advantages keep providing signal to the policy, and is eventually weighted "
                "more than the behavior cloned reference policy.",
                SEC51,
                "lambda_GAIL higher over the last 10% than over the first, and above "
                "lambda_reference there",
                (Climbs("gaps"), EndsAbove("gaps")),
            ),
            Part(
                "In all this while, the policy entropy does not stray far enough away from a "
                "high entropy reference to cause its lambda to increase from 0.",
                SEC51,
                "lambda_entropy never leaves 0 in any run",
                (StaysZero("largest"),),
            ),
            Part(
                "Behavior cloning is heavily used near the beginning of learning",
                "Fig. 2 caption",
                "lambda_reference above lambda_GAIL over the first 10%, and BC's term lambda * d "
                "peaks in the first tenth of training",
                (UsedEarly("gaps", "weight"),),
            ),
            Part(
                "Conservative updates are used throughout",
                "Fig. 2 caption",
                "lambda_conserve above 0 in 90% of epochs",
                (UsedThroughout("lambdas", "conserve", "weight"),),
            ),
        ),
        figures=("fig2", "weights_fig2"),
        rule_change="each sentence of Fig. 2 is one part, judged once; BC's early use is read "
        "from its weight lambda * d, not from lambda (which starts at 0); a multiplier that "
        "never acted is inconclusive; one part holding makes the claim partly reproduced",
    ),
)
