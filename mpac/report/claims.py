"""The paper's claims as data: what each one reads, the rule each of its parts must meet, and its
wording (the paper's, and ours around the numbers).

A claim is built from three kinds of declaration, each computed by one function of
:mod:`mpac.report.reproduction` and rendered by one of :mod:`mpac.report.render`:

- a **measure** (``Compare``, ``Constraints``, ``LambdaGaps``, ...) reads runs and gives numbers;
  the claim names it by an id, so tables, parts and text can all refer to it;
- a **part** (``Expect``, ``NotWorse``, ``HeldThroughout``, ...) is one statement of the paper and
  the rule that decides whether the measures bear it out;
- a **block** (``Text``, ``Table``, ...) is evidence printed under the claim. ``Text`` is a
  template: ``{id}`` or ``{id.field:spec}`` is filled from the measures, and the spec names how
  :mod:`mpac.report.render` prints it (``est``, ``rel``, ``num``, ...).

A new rule is one new part type here plus one check function registered for it
(``reproduction.RULES``); a new measurement is one measure type plus one function
(``reproduction.MEASURES``). Results (:class:`ClaimResult`) are plain dataclasses, written to
``claims.json`` beside the report, so tests read verdicts and numbers rather than prose.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.resources import files
from typing import Any

from omegaconf import OmegaConf

from mpac.report.scores import IDENTICAL_SHARE, Comparison, Paired
from mpac.report.scores import MIN_SEEDS as MIN_SEEDS  # re-exported: the claims' rule

SUPPORTED = "supported"
NOT_SUPPORTED = "not supported"
NOT_TESTABLE = "not testable at this scale"
UNTESTABLE = (
    "untestable under this reading"  # a part whose multiplier never engaged, or identical arms
)
PENDING = "pending: runs missing"

CONSTRAINT_TOLERANCE = 0.10  # a constraint is met when its value <= threshold * 1.10
MIN_SHARE = 0.9  # share of epochs that must meet a claim-1 or claim-6 rule
# the multipliers' learning rate, as the M-PAC algo config sets it (the paper's appendix)
LAMBDA_LR = float(OmegaConf.load(files("mpac") / "conf" / "algo" / "mpac.yaml").lambda_lr)
# lambda "at a value where it can control" its constraint: the constraint term lambda * d reaches
# this share of the policy's entropy term (entropy_coef * H, the term A2C already adds) in some
# epoch (seed means); an order of magnitude below it, lambda weighs too little to steer
MIN_WEIGHT = 0.1

# how the text names a multiplier
LAMBDA_NAMES = {"gail": "lambda_GAIL", "reference": "lambda_reference"}

# --- measures -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Group:
    """The runs (seeds) of one variant of one artefact's sweep, on one env."""

    artefact: str
    variant: str
    env: str = "pendulum"


@dataclass(frozen=True)
class Compare:
    """X against Y on one score (a name of :data:`mpac.report.scores.SCORE_TEXT`). Without Y: X's
    final evaluations against the same runs' step-0 ones, i.e. did X learn at all."""

    x: Group
    y: Group | None = None
    score: str = "area_all"
    x_name: str = ""
    y_name: str = ""


@dataclass(frozen=True)
class Compares:
    """Several comparisons, shown and judged together."""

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
    """Per group and preference: the final constraint value against its threshold, the final
    lambda, and the epochs where lambda moved as projected gradient ascent says."""

    groups: tuple[Group, ...]
    tolerance: float = CONSTRAINT_TOLERANCE
    prefs: tuple[str, ...] = ()  # only these preferences (all of each group's when empty)


@dataclass(frozen=True)
class LambdaWeight:
    """Per preference of ``group``: the seed mean of lambda * d (the constraint's term in the
    loss) against the entropy term entropy_coef * H, at the epoch where their ratio peaks."""

    group: Group
    prefs: tuple[str, ...]
    entropy_coef: float = 0.1  # the paper's A2C entropy factor (and our config's)


@dataclass(frozen=True)
class LambdaGaps:
    """lambda_a - lambda_b over the first and last 10% of evaluations, and lambda_a's path."""

    group: Group
    a: str
    b: str


@dataclass(frozen=True)
class LargestLambda:
    """The largest multiplier of ``pref`` logged in any run of the groups."""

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
    """Comparisons shown beside a claim but not part of its verdict (another reading of the
    paper, e.g. another env): compared like any others, but pending on their own while a group
    they read has fewer than MIN_SEEDS finished runs, never making the claim pending."""

    rows: tuple[Compare, ...]


@dataclass(frozen=True)
class EntropyBound:
    """Per env of an artefact: the entropy preference's threshold in ``variant``'s config (as
    ``mpac.train`` composes it) against log |A|, the largest KL(pi || uniform) over the env's
    actions. A threshold at or above it can never bind there."""

    artefact: str
    variant: str


@dataclass(frozen=True)
class BudgetShare:
    """An artefact's training steps at its reproduction scale, as a share of the paper's."""

    artefact: str


@dataclass(frozen=True)
class PublishedTally:
    """The paper's own Table 1: M-PAC against the better of its A2C and PPO columns."""


# --- parts: a statement of the paper and the rule that decides it ------------------------------


@dataclass(frozen=True)
class Expect:
    """The comparison ``fact`` comes out ``relation`` (``{x}`` in the text is X's name)."""

    text: str
    fact: str
    relation: str = "better"


@dataclass(frozen=True)
class NotWorse:
    """Non-inferiority: for every comparison of the list ``fact``, the interval of the median
    paired difference X - Y lies above -margin (the margin is stated with each comparison).
    Identical arms are not compared; untestable when every arm is identical."""

    text: str
    fact: str


@dataclass(frozen=True)
class HeldThroughout:
    """Every (group, preference) of the Constraints ``fact`` is within its threshold (+ the
    tolerance) in at least ``min_share`` of all training epochs, over the group's runs."""

    text: str
    fact: str
    min_share: float = MIN_SHARE


@dataclass(frozen=True)
class LambdaFollows:
    """Lambda moved as projected gradient ascent says in at least ``min_share`` of the epochs
    where its multiplier was in play (above 0, or its constraint violated), counted only for the
    preferences whose multiplier engaged; *untestable under this reading* when none engaged."""

    text: str
    fact: str
    min_share: float = MIN_SHARE


@dataclass(frozen=True)
class UsedThroughout:
    """``pref``'s lambda is above 0 in at least ``min_share`` of the epochs of the Constraints
    ``fact`` (its first group)."""

    text: str
    fact: str
    pref: str
    min_share: float = MIN_SHARE


@dataclass(frozen=True)
class Controls:
    """``pref``'s lambda reaches a value where it can control its constraint: lambda * d at least
    ``min_weight`` of the entropy term in some epoch (LambdaWeight ``fact``), and the constraint
    it weighs then comes under control: in a majority of runs the multiplier engaged and the
    constraint settled within its threshold (Constraints ``constraints``, as :class:`Engaged`).
    The weight alone would pass on a large violation at the start, whatever came after."""

    text: str
    fact: str
    pref: str
    constraints: str
    min_weight: float = MIN_WEIGHT


@dataclass(frozen=True)
class Engaged:
    """The constraints ``prefs`` of the Constraints ``fact`` came under control: in a majority of
    runs the multiplier engaged (rose above 0 while violated) and the constraint then stayed met
    up to the end of training."""

    text: str
    fact: str
    prefs: tuple[str, ...]


@dataclass(frozen=True)
class StartsAbove:
    """lambda_b is above lambda_a over the first 10% (the LambdaGaps ``fact``'s early interval of
    a - b below 0), and lambda_b is used most near the beginning: its first 10% above its last
    10%, run by run (interval above 0)."""

    text: str
    fact: str


@dataclass(frozen=True)
class EarlyGain:
    """X is better than Y early, and by more early than late (the median paired difference where
    both windows are paired, else the IQM gap)."""

    text: str
    early: str
    late: str


@dataclass(frozen=True)
class EndsAbove:
    """lambda_a ends above lambda_b (the interval of the last-10% gap above 0), having climbed."""

    text: str
    fact: str


@dataclass(frozen=True)
class StaysZero:
    """The LargestLambda ``fact`` is 0: the multiplier never left 0."""

    text: str
    fact: str


@dataclass(frozen=True)
class AtScale:
    """The artefact was run at the named scale (claims about a budget we did not run)."""

    text: str
    artefact: str
    scale: str = "paper"


@dataclass(frozen=True)
class AleTally:
    """Per game, M-PAC beats, ties or loses against both our A2C and the paper's PPO (see
    ``reproduction.ale_outcome``); the counts must be the paper's."""

    text: str
    fact: str  # EachEnv: M-PAC against our A2C on each game of ``artefact``
    artefact: str
    variant: str  # M-PAC's variant there (its mean score is set against PPO's)
    expected: tuple[tuple[str, int], ...]
    id: str = "tally"  # the name its result has in the claim's ``why``


Part = (
    Expect
    | NotWorse
    | HeldThroughout
    | LambdaFollows
    | UsedThroughout
    | Controls
    | Engaged
    | StartsAbove
    | EarlyGain
    | EndsAbove
    | StaysZero
    | AtScale
    | AleTally
)


@dataclass(frozen=True)
class Gate:
    """A precondition: when its rule fails the claim is *not testable at this scale*, because
    ``why`` (a template, like Text)."""

    rule: Part
    why: str


# --- blocks: evidence printed under a claim ----------------------------------------------------


@dataclass(frozen=True)
class Text:
    """A template filled from the measures; left out when the measure ``needs`` has no value."""

    template: str
    needs: str = ""


@dataclass(frozen=True)
class Table:
    """The comparisons (or lists of them) named, in one table."""

    facts: tuple[str, ...]


@dataclass(frozen=True)
class ConstraintTable:
    fact: str


@dataclass(frozen=True)
class PublishedTable:
    fact: str


@dataclass(frozen=True)
class WeightTable:
    """A LambdaWeight measure: lambda * d against the entropy term, per preference."""

    fact: str


@dataclass(frozen=True)
class AsideTable:
    """An Aside's comparisons in one table; left out while the aside is pending."""

    fact: str


Block = Text | Table | ConstraintTable | PublishedTable | WeightTable | AsideTable


@dataclass(frozen=True)
class Claim:
    number: int
    statement: str  # the paper's claim, as we test it
    artefacts: tuple[str, ...]  # figures linked below it
    facts: dict[str, Any]
    evidence: tuple[Block, ...]
    parts: tuple[Part, ...]
    gates: tuple[Gate, ...] = ()
    # the verdict's reason when it is decided: by default the parts; a claim of one part may
    # word it itself (templates, like Text), and then lists no parts block
    why: tuple[Text, ...] = ()


# --- results ------------------------------------------------------------------------------------


@dataclass
class Compared:
    """A computed comparison, with the seeds each side had, and its paired test where the groups
    share seeds (then the primary one: its relation is the comparison's)."""

    comparison: Comparison
    n: tuple[int, int]
    paired: Paired | None = None

    @property
    def relation(self) -> str:
        return self.paired.relation if self.paired is not None else self.comparison.relation


@dataclass
class PartResult:
    kind: str  # the part's type name, which the renderer dispatches on
    text: str  # what the paper says (with the part's own numbers filled in)
    holds: bool
    values: dict[str, Any]  # the numbers behind the verdict
    untestable: bool = False  # the reading has nothing to test (identical arms, idle multiplier)


@dataclass
class ClaimResult:
    number: int
    statement: str
    artefacts: tuple[str, ...]
    verdict: str
    facts: dict[str, Any]
    parts: list[PartResult] = field(default_factory=list)
    pending: list[dict[str, Any]] = field(default_factory=list)  # groups short of MIN_SEEDS
    gate: int | None = None  # index of the gate that failed (verdict: not testable)


# --- the claims ---------------------------------------------------------------------------------


def _g(artefact: str, variant: str, env: str = "pendulum") -> Group:
    return Group(artefact, variant, env)


FIG1A_ALL = _g("fig1a", "mpac-all")
FIG1A_A2C = _g("fig1a", "a2c")
FIG1B_A2C = _g("fig1b", "a2c")
FIG1B_VARIANTS = ("mpac", "mpac-entropy", "mpac-conserve")
FIG1B_OURS = tuple(_g("fig1b", v) for v in FIG1B_VARIANTS)
PACMAN_BASE, PACMAN_DEMOS = _g("fig3", "mpac", "ms_pacman"), _g("fig3", "mpac-all", "ms_pacman")

CLAIM_CONSTRAINTS = Claim(
    number=1,
    statement="M-PAC respects the constraints while maximising reward: a preference's lambda "
    "rises while it is violated beyond its threshold, to a value that holds it there.",
    artefacts=("fig1a", "fig1b", "fig2"),
    facts={
        "constraints": Constraints((FIG1A_ALL, *FIG1B_OURS)),
        "reward": Compares(
            (
                Compare(FIG1A_ALL, FIG1A_A2C, "area_last10"),
                *(Compare(g, FIG1B_A2C, "area_last10") for g in FIG1B_OURS),
            )
        ),
    },
    evidence=(
        Text(
            "Pendulum, paper budget. A constraint is *within* its threshold in an epoch when the "
            "epoch's mean constraint value is at most its threshold + {constraints.tolerance:.0%}; "
            "it is judged over all of training (every epoch of every run), not at the end only. "
            "*Settles from*: the median over runs of the first epoch after which it stays within "
            "(the runs that do, of all). A multiplier *engaged* in a run when it rose above 0 "
            "in an epoch whose constraint was violated. *Final* is the mean over the last 10% of "
            "evaluations. Lambda *moved as the rule says* in an epoch when it rose while the "
            "constraint was above its threshold, or fell (or stayed at 0) while it was below; "
            "epochs where the multiplier sat at 0 with its constraint met are not counted (they "
            "agree with any rule). This is the update rule itself (each update moves lambda by "
            "its batch's violation, projected at 0), so it checks that the code does what the "
            "paper says more than it tests the paper: an epoch disagrees only where lambda touched "
            "0 within it, and the part names the cell with the lowest share beside the pooled one. "
            "A row whose runs are another row's, seed for seed (an arm whose other multipliers "
            "never moved), is shown but counted once, under the first group."
        ),
        ConstraintTable("constraints"),
        Text(
            "The paper (Section 3) says that lambda is increased while the preference is violated "
            'beyond its threshold and "decreases to 0 if the preference metric stays within that '
            'threshold" (the brief: *returns to 0 when the preference is satisfied*). The second '
            "part below checks the direction, epoch by epoch; whether lambda also reaches 0 within "
            "the budget is the last column, reported beside the verdict and not a part of it, "
            "because the sentence describes the update rule and sets no time for it: a satisfied "
            f"constraint lowers lambda by only the learning rate ({LAMBDA_LR:g}) times its slack "
            "per update, so a lambda that rose far (reference) cannot fall back to 0 within the "
            "budget however long its constraint is met."
        ),
        Text(
            "Reward: each group above against the A2C of its figure, on the mean of the last 10% "
            "of evaluations. *Not worse* is tested as "
            "non-inferiority: the 95% interval of the median paired difference (X - Y, seed by "
            "seed) lies above minus the margin, 5% of the observed range (from the step-0 IQM "
            "of both groups' runs to the better group's IQM)."
        ),
        Table(("reward",)),
    ),
    parts=(
        HeldThroughout(
            f"each constraint holds over training: within its threshold + "
            f"{CONSTRAINT_TOLERANCE:.0%} in at least "
            "{min_share:.0%} of epochs, in every group",
            "constraints",
        ),
        LambdaFollows(
            "lambda rises while its preference is violated and falls while it is not (in at "
            "least {min_share:.0%} of the epochs where its multiplier is in play, over the "
            "multipliers that engaged)",
            "constraints",
        ),
        NotWorse(
            "reward is not given up for them: no group is worse than A2C by more than the margin "
            "(non-inferiority, paired)",
            "reward",
        ),
    ),
)

_ABLATION_ROWS = ("faster", "bc_only", "gail_only", "no_ref_early", "no_ref_late")
CLAIM_DEMONSTRATIONS_PENDULUM = Claim(
    number=2,
    statement="With demonstrations on Pendulum, both the reference (behaviour cloning) and the "
    "GAIL preference guide M-PAC to the optimal behaviour faster than A2C; the reference helps "
    "most early, and lambda_GAIL keeps climbing until it is weighted more than lambda_reference.",
    artefacts=("fig1a", "fig2"),
    facts={
        "faster": Compare(FIG1A_ALL, FIG1A_A2C),
        "bc_only": Compare(_g("fig1a", "mpac-all-no-gail"), FIG1A_A2C),
        "gail_only": Compare(_g("fig1a", "mpac-all-no-reference"), FIG1A_A2C),
        "no_ref_early": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-reference"), "area_early"),
        "no_ref_late": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-reference"), "area_late"),
        "no_gail_early": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-gail"), "area_early"),
        "no_gail_late": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-gail"), "area_late"),
        "no_entropy": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-entropy")),
        "no_conserve": Compare(FIG1A_ALL, _g("fig1a", "mpac-all-no-conserve")),
        "gaps": LambdaGaps(FIG1A_ALL, "gail", "reference"),
    },
    evidence=(
        Text(
            "Pendulum, paper budget, with demonstrations (Fig. 1a). X = M-PAC with all four "
            "preferences."
        ),
        Table((*_ABLATION_ROWS, "no_gail_early", "no_gail_late", "no_entropy", "no_conserve")),
        Text(
            "Multipliers of M-PAC (all four), Fig. 2: lambda_GAIL - lambda_reference, mean over "
            "seeds [95% bootstrap CI]: first 10% of training {gaps.early:est}, last 10% "
            "{gaps.late:est} (n = {gaps.late.n}). lambda_GAIL itself {gaps:path}. This is the "
            "same measure on the same runs as claim 6's GAIL part: the paper says it in Fig. 2's "
            "paragraph, the brief puts it in this claim too, so one finding decides a part of "
            "each, while the learning-speed parts are this claim's own."
        ),
        Text(
            'The brief (PAPER_NOTES.md) reads "GAIL later" as *removing GAIL slows late '
            "learning*; the paper "
            'says it of lambda (Fig. 2: GAIL "is increasingly employed during later stages"), '
            "so the lambda part is the one checked. The rows without GAIL show the ablation: "
            "{no_gail_late:rel} on the last third."
        ),
    ),
    parts=(
        Expect("M-PAC with demonstrations learns faster than A2C", "faster"),
        Expect("the reference alone (without GAIL) learns faster than A2C", "bc_only"),
        Expect("GAIL alone (without the reference) learns faster than A2C", "gail_only"),
        EarlyGain(
            "removing reference slows early learning, and by more than late learning",
            "no_ref_early",
            "no_ref_late",
        ),
        EndsAbove(
            "lambda_GAIL climbs relative to lambda_reference and ends above it "
            "(the CI of their gap over the last 10% above 0)",
            "gaps",
        ),
    ),
)

_FASTER = {"ec": FIG1B_OURS[0], "e": FIG1B_OURS[1], "c": FIG1B_OURS[2]}
CLAIM_ENTROPY_CONSERVE_PENDULUM = Claim(
    number=3,
    statement="Entropy and conserve, alone and together, learn faster than A2C on Pendulum; the "
    "entropy lambda stays 0.",
    artefacts=("fig1b", "fig1b_acrobot"),
    facts={
        **{k: Compare(g, FIG1B_A2C) for k, g in _FASTER.items()},
        "finals": Compares(
            tuple(
                Compare(g, FIG1B_A2C, score)
                for score in ("final_score", "area_last10")
                for g in FIG1B_OURS
            )
        ),
        # the two arms that differ only by the entropy preference: identical when it never binds
        "twins": Compare(FIG1B_OURS[0], FIG1B_OURS[2]),
        # the paper says it of Fig. 2 (all four, with demonstrations); PAPER_NOTES puts it here
        "largest": LargestLambda((*FIG1B_OURS[:2], _g("fig2", "mpac-all")), "entropy"),
        "bound": EntropyBound("fig1b", "mpac-entropy"),
        # the appendix's Acrobot heading: the same ablation there, beside the verdict, not in it
        "acrobot": Aside(
            tuple(
                Compare(_g("fig1b_acrobot", v, "acrobot"), _g("fig1b_acrobot", "a2c", "acrobot"))
                for v in FIG1B_VARIANTS
            )
        ),
        "acrobot_bound": EntropyBound("fig1b_acrobot", "mpac-entropy"),
    },
    evidence=(
        Text(
            "Pendulum, paper budget, no demonstrations (Fig. 1b). *Learns faster* is tested as "
            "superiority, paired by seed (variants of one seed share initial weights and env "
            "seeds): the 95% interval of the median per-seed difference of areas above 0, with "
            "the Wilcoxon signed-rank p beside it; rliable's unpaired IQMs and P(X > Y) are "
            "shown too. Arms whose evaluation curves are equal seed for seed (in at least "
            f"{IDENTICAL_SHARE:.0%} of seeds: an entropy multiplier that never leaves 0 makes "
            "M-PAC's loss A2C's) are "
            "*identical*, and a part about them is untestable under this reading."
        ),
        Table((*_FASTER, "finals")),
        Text(
            "The parts about M-PAC (entropy + conserve) and M-PAC (conserve) are one result, not "
            "two, when these arms are identical, since they differ only by the entropy "
            "preference. The first against the second, area under the curve: {twins:rel}."
        ),
        Table(("twins",)),
        Text(
            "Largest entropy multiplier logged in any run of {largest.labels[0]}, "
            "{largest.labels[1]} (Fig. 1b) or {largest.labels[2]} (Fig. 2, where the paper says "
            "it): {largest.value:num}, above 0 at some point in {largest.left_zero} of "
            "{largest.runs} runs. The paper says it of Fig. 2's runs only (claim 6, same rule); "
            "the brief says it of Fig. 1b's too, and this part follows the brief, so that the "
            "readings that rerun Fig. 1b's arms (torque bins, Acrobot) test it where Fig. 2's "
            "runs are not remade. Our choices make it likely: with "
            "{bound.envs[pendulum].actions} torque values the KL to the uniform policy is at most "
            "log {bound.envs[pendulum].actions} = {bound.envs[pendulum].bound:.2f} against a "
            "threshold of {bound.envs[pendulum].threshold:g} (both from the variant's config), "
            "so the constraint binds only near a deterministic policy, and M-PAC keeps A2C's "
            "entropy bonus (paper/CHOICES.md)."
        ),
        Text(
            "**Acrobot, a separate reading, not part of the verdict.** The appendix lists the "
            "classic-control hyper-parameters under an Acrobot heading, while the text and Fig. "
            "1b are Pendulum's, so the same ablation is also run on Acrobot-v1 "
            "(sweeps/fig1b_acrobot.yaml, the paper's budget) and compared with the same paired "
            "rules, area under the curve against A2C: {acrobot:aside}. There, "
            "{acrobot_bound:unbound}."
        ),
        AsideTable("acrobot"),
    ),
    parts=(
        *(Expect("{x} learns faster than A2C (superiority, paired)", k) for k in _FASTER),
        StaysZero("the entropy lambda stays 0 in every run", "largest"),
    ),
)

CLAIM_DEMONSTRATIONS_PACMAN = Claim(
    number=4,
    statement="Demonstrations accelerate M-PAC on Ms. Pac-Man.",
    artefacts=("fig3",),
    facts={
        "speed": Compare(PACMAN_DEMOS, PACMAN_BASE),
        "final": Compare(PACMAN_DEMOS, PACMAN_BASE, "final_score"),
        "check": Compare(PACMAN_BASE, score="final_score"),
        "expert": ExpertBeside("ms_pacman", "fig3", PACMAN_BASE),
        "budget": BudgetShare("fig3"),
        "constraints": Constraints((PACMAN_DEMOS,), prefs=("reference", "gail")),
    },
    evidence=(
        Text("Ms. Pac-Man, {budget:share}."),
        Table(("speed", "final", "check")),
        Text(
            "The demonstration constraints of M-PAC with demonstrations, over all of training "
            "(read as in claim 1; the gate needs each to engage and settle in most runs):"
        ),
        ConstraintTable("constraints"),
        Text(
            "The demonstrations come from an A2C expert trained by the workflow at this scale; "
            "it scored {expert.score:num} ± {expert.std:num} (mean ± std over {expert.episodes} "
            "episodes), against a final-evaluation IQM of {expert.against:num} for M-PAC without "
            "demonstrations: the demonstrations show play {expert.better:better} than M-PAC "
            "reaches without them (the paper's came from a human player).",
            needs="expert",
        ),
    ),
    gates=(
        Gate(
            Expect("M-PAC without demonstrations learns at this budget", "check"),
            "M-PAC without demonstrations did not learn measurably at this budget (its final "
            "evaluations are not above its step-0 ones), so there is no learning to accelerate",
        ),
        Gate(
            Engaged(
                "the demonstration constraints came under control at this budget",
                "constraints",
                ("reference", "gail"),
            ),
            "the demonstration constraints did not come under control at this budget (in a "
            "majority of runs their multiplier engaged and they then stayed within threshold up "
            "to the end): {constraints:control}; a demonstration effect is not testable before "
            "its preferences steer the policy",
        ),
    ),
    parts=(Expect("M-PAC with demonstrations learns faster than M-PAC without", "speed"),),
    why=(
        Text(
            "M-PAC with demonstrations against M-PAC without, on the area under the curve: "
            "{speed:rel}, at {budget:share}"
        ),
        Text(
            ", with demonstrations from an A2C expert scoring {expert.score:num} against "
            "{expert.against:num} for M-PAC without them (the paper's: a human)",
            needs="expert",
        ),
    ),
)

CLAIM_ALE = Claim(
    number=5,
    statement="On ALE, M-PAC (entropy + conserve) beats A2C and PPO on 3 games, ties on 1, loses "
    "on 3.",
    artefacts=("table1", "fig4"),
    facts={
        "published": PublishedTally(),
        "games": EachEnv("table1", "mpac", "a2c", "final_score", "M-PAC, {env}", "A2C, {env}"),
        "a2c_learned": EachEnv("table1", "a2c", x_name="A2C, {env}"),
        "budget": BudgetShare("table1"),
        "entropy": EntropyBound("table1", "mpac"),
    },
    evidence=(
        Text(
            "The paper's own numbers (Table 1): M-PAC is {published.higher} higher, "
            "{published.lower} lower than the better of A2C and PPO; the closest of the lower "
            "ones (the text's tie) is {published.tie}."
        ),
        PublishedTable("published"),
        Text(
            "Ours, {budget:share}: M-PAC against our A2C per game (final evaluation), and "
            "whether our A2C learned at all."
        ),
        Table(("games", "a2c_learned")),
        Text("M-PAC against our A2C: {games:tally}."),
        Text(
            "M-PAC's entropy preference bounds KL(pi || uniform), which is at most log |A| "
            "over an env's actions (thresholds and action counts from each game's config): "
            "{entropy:unbound}."
        ),
    ),
    gates=(
        Gate(
            AtScale("the runs have the paper's budget", "table1"),
            "the claim is about final scores after 10M agent steps against PPO, which is quoted, "
            "not rerun; our runs have {budget:share}, and our A2C learned measurably on "
            "{a2c_learned:n_better} of {a2c_learned:len} games",
        ),
    ),
    parts=(
        AleTally(
            "M-PAC beats A2C and PPO on 3 games, ties on 1, loses on 3",
            "games",
            "table1",
            "mpac",
            (("beats", 3), ("ties", 1), ("loses", 3)),
        ),
    ),
    why=(
        Text(
            "against the better of our A2C and the paper's PPO, M-PAC {tally.found:outcomes} "
            "(the paper: {tally.expected:outcomes})"
        ),
    ),
)

FIG2 = _g("fig2", "mpac-all")
CLAIM_MULTIPLIERS = Claim(
    number=6,
    statement="Fig. 2: the reference (BC) and conserve multipliers shoot up to a value where "
    "they control their constraints; BC is heavily used near the beginning, GAIL increasingly "
    "later; conservative updates are used throughout, while entropy is not needed.",
    artefacts=("fig2",),
    facts={
        "lambdas": Constraints((FIG2,)),
        "weight": LambdaWeight(FIG2, ("reference", "conserve")),
        "gaps": LambdaGaps(FIG2, "gail", "reference"),
        "largest": LargestLambda((FIG2,), "entropy"),
    },
    evidence=(
        Text(
            "Pendulum, paper budget, M-PAC with all four preferences (Fig. 2). Each sentence the "
            "paper says of Fig. 2 is one part. Readings: *heavily used near the beginning* is "
            "lambda_reference above lambda_GAIL over the first 10% of training and above its own "
            "value over the last 10% (the caption contrasts the beginning with the later "
            "stages, so BC's weight near the beginning is read against its own later weight too, "
            "not against GAIL's alone); *increasingly "
            "employed later* is lambda_GAIL ending above lambda_reference (claim 2's part); "
            "*used throughout* is lambda_conserve above 0 in at least 90% of epochs; *a value "
            "where it can control* is the constraint's term in the loss, lambda * d (seed means), "
            "reaching at least 10% of the entropy term A2C adds (entropy_coef "
            "{weight.entropy_coef} x the policy's entropy H) in some epoch (an order of magnitude "
            "below that, lambda weighs too little against the policy's other terms to steer it), "
            "and the constraint then coming under control: in most runs the multiplier engaged "
            "and the constraint settled within its threshold (the table's columns), since a large "
            "violation at the start makes lambda * d large whatever follows."
        ),
        ConstraintTable("lambdas"),
        WeightTable("weight"),
    ),
    parts=(
        StartsAbove(
            '"Behavior cloning is heavily used near the beginning of learning": lambda_reference '
            "is above lambda_GAIL over the first 10%, and above its own value over the last 10%",
            "gaps",
        ),
        EndsAbove(
            '"GAIL is increasingly employed during later stages": lambda_GAIL ends above '
            "lambda_reference",
            "gaps",
        ),
        UsedThroughout(
            '"Conservative updates are used throughout": lambda_conserve above 0 in at least '
            "{min_share:.0%} of epochs",
            "lambdas",
            "conserve",
        ),
        StaysZero('"entropy isn\'t needed": lambda_entropy never leaves 0', "largest"),
        *(
            Controls(
                f'the {name} lambda "shoots up to a value where it can control" its constraint: '
                "lambda * d reaches {min_weight:.0%} of the entropy term, and the constraint "
                "then settles within its threshold in most runs",
                "weight",
                pref,
                "lambdas",
            )
            for pref, name in (("reference", "BC (reference)"), ("conserve", "conserve"))
        ),
    ),
)

CLAIMS: tuple[Claim, ...] = (
    CLAIM_CONSTRAINTS,
    CLAIM_DEMONSTRATIONS_PENDULUM,
    CLAIM_ENTROPY_CONSERVE_PENDULUM,
    CLAIM_DEMONSTRATIONS_PACMAN,
    CLAIM_ALE,
    CLAIM_MULTIPLIERS,
)
