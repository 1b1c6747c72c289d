"""The reproduction report, ``paper/REPRODUCTION.md``: each claim of the paper against our runs.

``python -m mpac.report reproduction --out paper/REPRODUCTION.md`` (the workflow's ``report``
target) reads the committed runs of every sweep at its ``reproduce_at`` scale, draws the figures
beside the report, and checks the five claims of ``PAPER_NOTES.md`` one by one. A verdict follows
from numbers printed next to it, by rules stated in the report:

- two groups differ only when the bootstrap interval of rliable's probability of improvement
  excludes 1/2 (:mod:`.scores`);
- a claim needs at least :data:`MIN_SEEDS` finished seeds in every group it reads; with fewer
  it is *pending* and names what is missing;
- a claim about learning is *not testable at this scale* when the runs it reads did not learn
  measurably at the budget they were run at (final against step-0 evaluations).

The report holds no timestamp, so a rebuild from the same runs gives the same file.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mpac.plan.sweeps import Plan, describe_budget, load_sweeps
from mpac.report.figures import curves_figure, lambdas_figure, plt
from mpac.report.runs import RunSet, collect, left_out_notes, load_run
from mpac.report.scores import (
    BETTER,
    SCORE_TEXT,
    WORSE,
    Comparison,
    area,
    column_window,
    compare,
    final_score,
    learned,
    scores,
)
from mpac.report.stats import Estimate, bootstrap_ci, iqm_ci
from mpac.report.table import build_table1, load_published, to_markdown

MIN_SEEDS = 5
CONSTRAINT_TOLERANCE = 0.10  # a constraint is met when its final value <= threshold * 1.10
MIN_SHARE = 0.9  # share of (run, preference) pairs that must meet the rule for claim 1

SUPPORTED = "supported"
NOT_SUPPORTED = "not supported"
NOT_TESTABLE = "not testable at this scale"
PENDING = "pending: runs missing"


@dataclass
class Claim:
    number: int
    statement: str
    artefacts: tuple[str, ...]
    verdict: str = PENDING
    why: str = ""
    evidence: list[str] = field(default_factory=list)  # markdown blocks


@dataclass
class Context:
    """Every sweep's runs at its reproduction scale."""

    plan: Plan
    results: Path
    runsets: dict[str, dict[tuple[str, str], RunSet]]

    def group(self, artefact: str, env: str, variant: str) -> RunSet:
        return self.runsets[artefact][(env, variant)]

    def scale(self, artefact: str) -> str:
        return self.plan.sweeps[artefact].reproduce_at


def load_context(results: str | Path = "results", sweeps: str | Path = "sweeps") -> Context:
    plan = load_sweeps(sweeps)
    runsets = {}
    for name, sweep in plan.sweeps.items():
        scale = sweep.reproduce_at
        runsets[name] = {
            (env, v.id): collect(results, scale, env, v, sweep.seeds[scale], sweep.budgets[scale])
            for env in sweep.envs
            for v in sweep.variants
        }
    return Context(plan, Path(results), runsets)


# --- formatting ------------------------------------------------------------------------------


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


COMPARISON_HEADER = (
    "| X | Y | score | IQM of X [95% CI] | IQM of Y [95% CI] | P(X > Y) [95% CI] | n (X, Y) "
    "| X is |\n|---|---|---|---:|---:|---:|---:|---|"
)


def comparison_row(c: Comparison, n: tuple[int, int]) -> str:
    return (
        f"| {c.x} | {c.y} | {SCORE_TEXT.get(c.score, c.score)} | {fmt_est(c.x_iqm)} "
        f"| {fmt_est(c.y_iqm)} | {fmt_est(c.poi, 2)} | {n[0]}, {n[1]} | **{c.relation}** |"
    )


def comparison_table(rows: list[tuple[Comparison, tuple[int, int]]]) -> str:
    return "\n".join([COMPARISON_HEADER, *(comparison_row(c, n) for c, n in rows)])


def pending(groups: list[RunSet]) -> str | None:
    """Why a claim must wait: the groups with fewer than MIN_SEEDS finished runs."""
    short = [g for g in groups if g.n < MIN_SEEDS]
    if not short:
        return None
    return "; ".join(
        f"{g.env} / {g.variant.id}: {g.n} of {len(g.seeds)} seeds finished" for g in short
    )


def _pair(x: RunSet, y: RunSet, score, x_name: str = "", y_name: str = ""):
    return compare(x, y, score, x_name, y_name), (x.n, y.n)


# --- claim 1: constraints ----------------------------------------------------------------------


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
        delta = lam[t] - lam[t - 1]
        total += 1
        if value[t] > threshold[t]:
            agree += delta > 0
        else:
            agree += delta < 0 or lam[t] == 0.0
    return agree, total


def claim_constraints(ctx: Context) -> Claim:
    claim = Claim(
        1,
        "M-PAC respects the constraints while maximising reward: a preference's lambda rises "
        "while it is violated beyond its threshold, to a value that holds it there.",
        ("fig1a", "fig1b", "fig2"),
    )
    cells = [
        ("fig1a", "mpac-all"),
        ("fig1b", "mpac"),
        ("fig1b", "mpac-entropy"),
        ("fig1b", "mpac-conserve"),
    ]
    baselines = {
        artefact: ctx.group(artefact, "pendulum", "a2c") for artefact in ("fig1a", "fig1b")
    }
    groups = [ctx.group(artefact, "pendulum", v) for artefact, v in cells]
    reward = [
        _pair(g, baselines[artefact], area("last10"))
        for g, (artefact, _) in zip(groups, cells, strict=True)
    ]
    rows = [
        "| run group | preference | threshold | final constraint value, IQM [95% CI] "
        "| runs meeting it | final lambda, IQM [95% CI] | epochs where lambda moved as the "
        "rule says | runs where lambda rose, then fell back to 0 |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    met = pairs = agree = total = 0
    for g in groups:
        for pref in g.variant.preferences:
            if not g.n:
                continue
            final_value = scores(g, column_window(f"violation/{pref}"))
            final_lambda = scores(g, column_window(f"lambda/{pref}"))
            threshold = float(next(iter(g.runs.values())).metrics[f"threshold/{pref}"].iloc[0])
            ok = int((final_value <= threshold * (1 + CONSTRAINT_TOLERANCE)).sum())
            counts = [lambda_follows_violation(r, pref) for r in g.runs.values()]
            a, t = sum(c[0] for c in counts), sum(c[1] for c in counts)
            returned = 0
            for r in g.runs.values():
                lam = r.metrics[f"lambda/{pref}"].to_numpy()
                first = np.flatnonzero(lam > 0)
                returned += bool(len(first) and (lam[first[0] :] == 0).any())
            met, pairs, agree, total = met + ok, pairs + g.n, agree + a, total + t
            rows.append(
                f"| {g.variant.label} | {pref} | {fmt(threshold)} "
                f"| {fmt_est(iqm_or_nan(final_value))} | {ok} of {g.n} "
                f"| {fmt_est(iqm_or_nan(final_lambda), 2)} | {a} of {t} "
                f"({100 * a / max(t, 1):.1f}%) | {returned} of {g.n} |"
            )
    claim.evidence.append(
        "Pendulum, paper budget. *Final* is the mean over the last 10% of evaluations; a "
        f"constraint is *met* when its final value is at most its threshold + "
        f"{CONSTRAINT_TOLERANCE:.0%} (a binding constraint settles near its threshold, one "
        "that does not bind stays below it). Lambda *moved as the rule says* in an epoch when "
        "it rose while the constraint was above its threshold, or fell (or stayed at 0) while "
        "it was below.\n\n" + "\n".join(rows)
    )
    claim.evidence.append(
        "PAPER_NOTES.md adds that lambda *returns to 0 when the preference is satisfied*; the "
        'paper does not say so (it says the reference and conserve lambdas shoot up "to a value '
        'where it can control these values according to the threshold"), so that is not a part '
        "of the verdict; the last column shows it. A satisfied constraint lowers lambda by only "
        "the learning rate (1e-4) times its slack per update, so a lambda that rose far "
        "(reference) cannot fall back to 0 within the budget.\n\n"
        "Reward, while the constraints hold: each group above against the A2C of its figure, on "
        "the mean of the last 10% of evaluations.\n\n" + comparison_table(reward)
    )
    wait = pending([*groups, *baselines.values()])
    if wait:
        claim.verdict, claim.why = PENDING, wait
        return claim
    share, moved = met / max(pairs, 1), agree / max(total, 1)
    _parts_verdict(
        claim,
        [
            (
                f"the constraints hold at the end (in at least {MIN_SHARE:.0%} of (run, "
                "preference) pairs)",
                f"{met} of {pairs} ({share:.0%})",
                share >= MIN_SHARE,
            ),
            (
                f"lambda rises while its preference is violated and falls while it is not (in "
                f"at least {MIN_SHARE:.0%} of epochs)",
                f"{agree} of {total} epochs ({moved:.1%})",
                moved >= MIN_SHARE,
            ),
            (
                "reward is not given up for them: no group ends worse than A2C",
                _by_relation(reward, lambda c: c.x, ": "),
                all(c.relation != WORSE for c, _ in reward),
            ),
        ],
    )
    return claim


def iqm_or_nan(values: np.ndarray) -> Estimate:
    values = values[~np.isnan(values)]
    return iqm_ci(values) if len(values) else Estimate(math.nan, math.nan, math.nan, 0)


# --- claims 2 and 3: Pendulum ------------------------------------------------------------------


def _parts_verdict(claim: Claim, parts: list[tuple[str, str, bool]]) -> None:
    """Each part is (what the paper says, what we found, whether the finding bears it out)."""
    text = {part: f"*{part}* (found: {found})" for part, found, _ in parts}
    lines = [f"- {'holds' if ok else 'does not hold'}: {text[part]}" for part, _, ok in parts]
    claim.evidence.append("Parts of the claim:\n\n" + "\n".join(lines))
    failed = [text[part] for part, _, ok in parts if not ok]
    claim.verdict = NOT_SUPPORTED if failed else SUPPORTED
    if failed:
        claim.why = "does not hold: " + "; ".join(failed)
    else:
        claim.why = "every part holds: " + "; ".join(text.values())


def _by_relation(rows: list, name: Callable[[Comparison], str], joint: str) -> str:
    """``better: a, b; no detectable difference: c``: comparisons grouped by their relation."""
    found: dict[str, list[str]] = {}
    for c, _ in rows:
        found.setdefault(c.relation, []).append(name(c))
    return "; ".join(f"{r}{joint}{', '.join(xs)}" for r, xs in sorted(found.items()))


def _relation_text(c: Comparison) -> str:
    return f"{c.relation}, P(X > Y) = {fmt_est(c.poi, 2)}"


def gap(c: Comparison) -> float:
    """How much X's IQM exceeds Y's."""
    return c.x_iqm.mean - c.y_iqm.mean


def lambda_gap(group: RunSet, a: str, b: str, last: bool) -> Estimate:
    """Mean over seeds of lambda_a - lambda_b over the first or last 10% of evaluations."""
    gap = scores(group, column_window(f"lambda/{a}", last=last)) - scores(
        group, column_window(f"lambda/{b}", last=last)
    )
    return bootstrap_ci(gap)


def lambda_path(group: RunSet, pref: str) -> str:
    """Where the seed-mean lambda of ``pref`` peaks, and where it ends (last 10% of evaluations)."""
    curves = [r.metrics.set_index("env_steps")[f"lambda/{pref}"] for r in group.runs.values()]
    if not curves:
        return "has no runs"
    mean = np.mean(np.vstack([c.to_numpy(dtype=np.float64) for c in curves]), axis=0)
    steps = curves[0].index.to_numpy()
    peak = int(np.argmax(mean))
    end = float(np.mean(scores(group, column_window(f"lambda/{pref}"))))
    return (
        f"peaks at {fmt(mean[peak])} at step {steps[peak]:,} of {steps[-1]:,} (mean over seeds) "
        f"and is {fmt(end)} over the last 10%"
    )


def claim_demonstrations_pendulum(ctx: Context) -> Claim:
    claim = Claim(
        2,
        "With demonstrations on Pendulum, both the reference (behaviour cloning) and the GAIL "
        "preference guide M-PAC to the optimal behaviour faster than A2C; the reference helps "
        "most early, and lambda_GAIL keeps climbing until it is weighted more than "
        "lambda_reference.",
        ("fig1a", "fig2"),
    )
    g = {v.id: ctx.group("fig1a", "pendulum", v.id) for v in ctx.plan.sweeps["fig1a"].variants}
    wait = pending(list(g.values()))
    everything, a2c = g["mpac-all"], g["a2c"]
    faster = _pair(everything, a2c, area("all"))
    bc_only = _pair(g["mpac-all-no-gail"], a2c, area("all"))
    gail_only = _pair(g["mpac-all-no-reference"], a2c, area("all"))
    no_ref_early = _pair(everything, g["mpac-all-no-reference"], area("early"))
    no_ref_late = _pair(everything, g["mpac-all-no-reference"], area("late"))
    no_gail_early = _pair(everything, g["mpac-all-no-gail"], area("early"))
    no_gail_late = _pair(everything, g["mpac-all-no-gail"], area("late"))
    ablations = [
        _pair(everything, g[v], area("all"))
        for v in ("mpac-all-no-entropy", "mpac-all-no-conserve")
    ]
    claim.evidence.append(
        "Pendulum, paper budget, with demonstrations (Fig. 1a). X = M-PAC with all four "
        "preferences.\n\n"
        + comparison_table(
            [
                faster,
                bc_only,
                gail_only,
                no_ref_early,
                no_ref_late,
                no_gail_early,
                no_gail_late,
                *ablations,
            ]
        )
    )
    early_gap = lambda_gap(everything, "gail", "reference", last=False)
    late_gap = lambda_gap(everything, "gail", "reference", last=True)
    gail_path = lambda_path(everything, "gail")
    claim.evidence.append(
        "Multipliers of M-PAC (all four), Fig. 2: lambda_GAIL - lambda_reference, mean over "
        f"seeds [95% bootstrap CI]: first 10% of training {fmt_est(early_gap)}, last 10% "
        f"{fmt_est(late_gap)} (n = {late_gap.n}). lambda_GAIL itself {gail_path}."
    )
    claim.evidence.append(
        'PAPER_NOTES.md reads "GAIL later" as *removing GAIL slows late learning*; the paper '
        'says it of lambda (Fig. 2: GAIL "is increasingly employed during later stages"), so '
        "the lambda part is the one checked. The rows without GAIL show the ablation: "
        f"{_relation_text(no_gail_late[0])} on the last third."
    )
    if wait:
        claim.verdict, claim.why = PENDING, wait
        return claim
    ref_early, ref_late = (gap(no_ref_early[0]), gap(no_ref_late[0]))
    _parts_verdict(
        claim,
        [
            (
                "M-PAC with demonstrations learns faster than A2C",
                _relation_text(faster[0]),
                faster[0].relation == BETTER,
            ),
            (
                "the reference alone (without GAIL) learns faster than A2C",
                _relation_text(bc_only[0]),
                bc_only[0].relation == BETTER,
            ),
            (
                "GAIL alone (without the reference) learns faster than A2C",
                _relation_text(gail_only[0]),
                gail_only[0].relation == BETTER,
            ),
            (
                "removing reference slows early learning, and by more than late learning",
                f"early {_relation_text(no_ref_early[0])}; IQM gap {fmt(ref_early)} early, "
                f"{fmt(ref_late)} late",
                no_ref_early[0].relation == BETTER and ref_early > ref_late,
            ),
            (
                "lambda_GAIL climbs relative to lambda_reference and ends above it "
                "(the CI of their gap over the last 10% above 0)",
                f"lambda_GAIL - lambda_reference is {fmt_est(early_gap)} over the first 10%, "
                f"{fmt_est(late_gap)} over the last 10%; lambda_GAIL {gail_path}",
                late_gap.has_interval and late_gap.low > 0 and early_gap.mean <= late_gap.mean,
            ),
        ],
    )
    return claim


def claim_entropy_conserve_pendulum(ctx: Context) -> Claim:
    claim = Claim(
        3,
        "Entropy and conserve, alone and together, learn faster than A2C on Pendulum; the entropy "
        "lambda stays 0.",
        ("fig1b",),
    )
    g = {v.id: ctx.group("fig1b", "pendulum", v.id) for v in ctx.plan.sweeps["fig1b"].variants}
    rows = [_pair(g[v], g["a2c"], area("all")) for v in ("mpac", "mpac-entropy", "mpac-conserve")]
    finals = [
        _pair(g[v], g["a2c"], score)
        for score in (final_score, area("last10"))
        for v in ("mpac", "mpac-entropy", "mpac-conserve")
    ]
    claim.evidence.append(
        "Pendulum, paper budget, no demonstrations (Fig. 1b).\n\n" + comparison_table(rows + finals)
    )
    # the paper says it of Fig. 2 (all four, with demonstrations); PAPER_NOTES puts it here
    with_entropy = [g["mpac"], g["mpac-entropy"], ctx.group("fig2", "pendulum", "mpac-all")]
    lambda_max = max(
        (float(r.metrics["lambda/entropy"].max()) for x in with_entropy for r in x.runs.values()),
        default=math.nan,
    )
    claim.evidence.append(
        "Largest entropy multiplier logged in any run of "
        + ", ".join(x.variant.label for x in with_entropy[:2])
        + f" (Fig. 1b) or {with_entropy[2].variant.label} (Fig. 2, where the paper says it): "
        f"{fmt(lambda_max)}. Our choices make it likely: with 11 torque values the KL to the "
        "uniform policy is at most log 11 = 2.40 against a threshold of 2, so the constraint "
        "binds only near a deterministic policy, and M-PAC keeps A2C's entropy bonus "
        "(paper/CHOICES.md)."
    )
    wait = pending([*g.values(), with_entropy[2]])
    if wait:
        claim.verdict, claim.why = PENDING, wait
        return claim
    _parts_verdict(
        claim,
        [
            *[
                (f"{c.x} learns faster than A2C", _relation_text(c), c.relation == BETTER)
                for c, _ in rows
            ],
            (
                "the entropy lambda stays 0 in every run",
                f"the largest logged is {fmt(lambda_max)}",
                lambda_max == 0.0,
            ),
        ],
    )
    return claim


# --- claims 4 and 5: ALE --------------------------------------------------------------------


def _budget_share(ctx: Context, artefact: str) -> str:
    sweep = ctx.plan.sweeps[artefact]
    scale = sweep.reproduce_at
    mine, theirs = sweep.budgets[scale], sweep.budgets["paper"]
    share = (mine["epochs"] * mine["steps_per_epoch"]) / (
        theirs["epochs"] * theirs["steps_per_epoch"]
    )
    return f"{share:.2%} of the paper's training steps ({scale} scale)"


def claim_demonstrations_pacman(ctx: Context) -> Claim:
    claim = Claim(4, "Demonstrations accelerate M-PAC on Ms. Pac-Man.", ("fig3",))
    base = ctx.group("fig3", "ms_pacman", "mpac")
    demos = ctx.group("fig3", "ms_pacman", "mpac-all")
    speed, final, check = (
        _pair(demos, base, area("all")),
        _pair(demos, base, final_score),
        (learned(base), (base.n, base.n)),
    )
    claim.evidence.append(
        f"Ms. Pac-Man, {_budget_share(ctx, 'fig3')}.\n\n" + comparison_table([speed, final, check])
    )
    expert = expert_summary(ctx, "ms_pacman", ctx.scale("fig3"))
    if expert:
        claim.evidence.append(
            "The demonstrations come from an A2C expert trained by the workflow at this scale; it "
            f"scored {fmt(expert['final_score'])} ± {fmt(expert['final_score_std'])} (mean ± std "
            f"over {expert['budget']['eval_episodes']} episodes), against a final-evaluation IQM "
            f"of {fmt(final[0].y_iqm.mean)} for M-PAC without demonstrations: the demonstrations "
            f"show play {'better' if expert['final_score'] > final[0].y_iqm.mean else 'no better'}"
            " than M-PAC reaches without them (the paper's came from a human player)."
        )
    wait = pending([base, demos])
    if wait:
        claim.verdict, claim.why = PENDING, wait
    elif check[0].relation != BETTER:
        claim.verdict = NOT_TESTABLE
        claim.why = (
            "M-PAC without demonstrations did not learn measurably at this budget (its final "
            "evaluations are not above its step-0 ones), so there is no learning to accelerate"
        )
    else:
        claim.verdict = SUPPORTED if speed[0].relation == BETTER else NOT_SUPPORTED
        claim.why = (
            "M-PAC with demonstrations against M-PAC without, on the area under the curve: "
            f"{_relation_text(speed[0])}, at {_budget_share(ctx, 'fig3')}"
        )
        if expert:
            claim.why += (
                f", with demonstrations from an A2C expert scoring {fmt(expert['final_score'])} "
                f"against {fmt(final[0].y_iqm.mean)} for M-PAC without them (the paper's: a human)"
            )
    return claim


def published_tally(published) -> tuple[str, str]:
    """The paper's own Table 1, M-PAC against the better of its A2C and PPO columns."""
    lines, wins = [], []
    for _, row in published.iterrows():
        mpac = float(row["mpac_paper_mpac"])
        best = max(row["mpac_paper_a2c"], row["mpac_paper_ppo"], key=float)
        rel = mpac / float(best) - 1
        wins.append(rel > 0)
        lines.append(
            f"| {row['game']} | {row['mpac_paper_mpac']} | {best} | {rel:+.1%} "
            f"| {'higher' if rel > 0 else 'lower'} |"
        )
    table = "\n".join(
        [
            "| game | M-PAC (paper) | best of A2C, PPO (paper) | M-PAC vs best | |",
            "|---|---:|---:|---:|---|",
            *lines,
        ]
    )
    return table, f"{sum(wins)} higher, {len(wins) - sum(wins)} lower"


def claim_ale(ctx: Context, published) -> Claim:
    claim = Claim(
        5,
        "On ALE, M-PAC (entropy + conserve) beats A2C and PPO on 3 games, ties on 1, loses on 3.",
        ("table1", "fig4"),
    )
    envs = ctx.plan.sweeps["table1"].envs
    rows, checks, groups = [], [], []
    for env in envs:
        mpac, a2c = ctx.group("table1", env, "mpac"), ctx.group("table1", env, "a2c")
        groups += [mpac, a2c]
        rows.append(_pair(mpac, a2c, final_score, f"M-PAC, {env}", f"A2C, {env}"))
        checks.append((learned(a2c, f"A2C, {env}"), (a2c.n, a2c.n)))
    tally = {r: sum(c.relation == r for c, _ in rows) for r in {c.relation for c, _ in rows}}
    table, paper_tally = published_tally(published)
    claim.evidence.append(
        "The paper's own numbers (Table 1): M-PAC is "
        f"{paper_tally} than the better of A2C and PPO; the text's tie is Pong "
        "(20.41 against PPO's 20.7).\n\n" + table
    )
    claim.evidence.append(
        f"Ours, {_budget_share(ctx, 'table1')}: M-PAC against our A2C per game (final "
        f"evaluation), and whether our A2C learned at all.\n\n"
        + comparison_table(rows + checks)
        + "\n\nM-PAC against our A2C: "
        + ", ".join(f"{r} on {n}" for r, n in sorted(tally.items()))
        + "."
    )
    wait = pending(groups)
    if wait:
        claim.verdict, claim.why = PENDING, wait
        return claim
    learned_games = sum(c.relation == BETTER for c, _ in checks)
    if ctx.scale("table1") != "paper":
        claim.verdict = NOT_TESTABLE
        claim.why = (
            f"the claim is about final scores after 10M agent steps against PPO, which is quoted, "
            f"not rerun; our runs have {_budget_share(ctx, 'table1')}, and our A2C learned "
            f"measurably on {learned_games} of {len(envs)} games"
        )
    else:
        outcomes = []
        for (c, _), env in zip(rows, envs, strict=True):
            mpac_mean = bootstrap_ci(ctx.group("table1", env, "mpac").final_scores())
            ppo = float(published.loc[env, "mpac_paper_ppo"])
            outcomes.append(ale_outcome(c, mpac_mean, ppo))
        counts = {o: outcomes.count(o) for o in ("beats", "ties", "loses")}
        claim.verdict = SUPPORTED if counts == PAPER_ALE_OUTCOMES else NOT_SUPPORTED
        claim.why = (
            "against the better of our A2C and the paper's PPO, M-PAC "
            + ", ".join(f"{o} on {n}" for o, n in counts.items())
            + " (the paper: "
            + ", ".join(f"{o} on {n}" for o, n in PAPER_ALE_OUTCOMES.items())
            + ")"
        )
    return claim


PAPER_ALE_OUTCOMES = {"beats": 3, "ties": 1, "loses": 3}


def ale_outcome(against_a2c: Comparison, mpac_mean: Estimate, ppo: float) -> str:
    """M-PAC on one game against both baselines: our A2C (rerun, compared by P(X > Y)) and PPO
    (quoted, so compared with the interval of M-PAC's mean score). It beats them when it is
    better than both, loses when it is worse than either, and ties otherwise."""
    if against_a2c.relation == WORSE or mpac_mean.high < ppo:
        return "loses"
    if against_a2c.relation == BETTER and mpac_mean.low > ppo:
        return "beats"
    return "ties"


# --- peer check and run inventory --------------------------------------------------------------


def peer_section(ctx: Context) -> list[str]:
    out = []
    for artefact in ("peer_pendulum", "peer_atari"):
        if artefact not in ctx.plan.sweeps:
            continue
        sweep = ctx.plan.sweeps[artefact]
        rows, verdicts, idle = [], [], []
        for env in sweep.envs:
            ours, peer = ctx.group(artefact, env, "a2c"), ctx.group(artefact, env, "sb3-a2c")
            against = [
                _pair(ours, peer, score, f"ours, {env}", f"SB3, {env}")
                for score in (final_score, area("last10"), area("all"))
            ]
            rows += against
            verdicts.append(
                f"{env}: " + _by_relation(against, lambda c: SCORE_TEXT[c.score], " on ")
            )
            # a check is only as sharp as the learning it compares: did either learn at all?
            checks = [learned(ours, f"ours, {env}"), learned(peer, f"SB3, {env}")]
            rows += [(checks[0], (ours.n, ours.n)), (checks[1], (peer.n, peer.n))]
            if any(c.relation != BETTER for c in checks):
                idle.append(env)
        budget = describe_budget(sweep.budgets[sweep.reproduce_at])
        caveat = (
            f"\n\nOn {', '.join(idle)} at least one learner did not learn measurably at this "
            "budget (final against step-0 evaluations), so there the check can only show that "
            "both start and stay level, not that they learn alike."
            if idle
            else ""
        )
        out.append(
            f"**{sweep.title}** ({sweep.reproduce_at} scale: {budget}).\n\n"
            + comparison_table(rows)
            + "\n\nOurs against SB3, by score: "
            + "; ".join(verdicts)
            + "."
            + caveat
            + f"\n\n![{artefact}](reproduction/{artefact}.png)"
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
    """The largest multiplier each preference reached in any M-PAC run on ``env``, and where."""
    largest: dict[str, tuple[float, str]] = {}
    for groups in ctx.runsets.values():
        for (group_env, _), g in groups.items():
            if group_env != env:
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


def expert_summary(ctx: Context, env: str, scale: str) -> dict | None:
    run = load_run(ctx.results / scale / "experts" / env, seed=0)
    return run.summary if run else None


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


# --- the report ------------------------------------------------------------------------------

CLAIMS: tuple[Callable[[Context], Claim], ...] = (
    claim_constraints,
    claim_demonstrations_pendulum,
    claim_entropy_conserve_pendulum,
    claim_demonstrations_pacman,
)


def draw_figures(ctx: Context, out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, sweep in ctx.plan.sweeps.items():
        if sweep.kind == "table":
            continue
        scale = sweep.reproduce_at
        draw = lambdas_figure if sweep.kind == "lambdas" else curves_figure
        groups = ctx.runsets[name]
        num_envs = next((g.num_envs() for g in groups.values() if g.num_envs()), None)
        budget = describe_budget(sweep.budgets[scale], num_envs)
        fig = draw(sweep, groups, scale, budget, sweep.seeds[scale])
        path = out_dir / f"{name}.png"
        tmp = path.with_name(f".{path.name}.tmp.png")
        fig.savefig(tmp, dpi=100, metadata={"Software": None})
        plt.close(fig)
        tmp.replace(path)
        paths.append(path)
    return paths


def render(ctx: Context, claims: list[Claim], published) -> str:
    t1 = ctx.plan.sweeps["table1"]
    table = build_table1(
        ctx.runsets["table1"],
        published,
        list(t1.envs),
        t1.reproduce_at,
        describe_budget(t1.budgets[t1.reproduce_at], 16),
        t1.seeds[t1.reproduce_at],
    )
    counts = {}
    for c in claims:
        counts[c.verdict] = counts.get(c.verdict, 0) + 1
    summary = [
        "| # | claim | verdict | why |",
        "|---|---|---|---|",
        *(f"| {c.number} | {c.statement} | **{c.verdict}** | {c.why} |" for c in claims),
    ]
    parts = [
        "# Reproduction report: Multi-Preference Actor Critic",
        "",
        "Made by `snakemake --cores 2 report` (`python -m mpac.report reproduction`) from the "
        "runs committed under `results/`; rebuilding it from the same runs gives this file again. "
        "Do not edit by hand.",
        "",
        "How to read it. Each claim of the paper (as listed in PAPER_NOTES.md) is checked with "
        "the runs named beside it, at the scale they were made at: the Pendulum figures at the "
        "paper's own budget, the ALE artefacts at the small budget (10M steps x 140 runs do not "
        "fit a laptop; docs/WORKFLOW.md). Groups of runs (seeds) are compared by rliable's "
        "interquartile mean (IQM) and probability of improvement P(X > Y); their 95% intervals "
        "are a stratified percentile bootstrap over seeds, done as rliable's StratifiedBootstrap "
        "does (mpac/report/stats.py). X is *better* or *worse* than Y only when "
        "the interval of P(X > Y) excludes 0.5; otherwise there is *no detectable difference*. "
        "*Learns faster* means better on the area under the evaluation curve. A claim is "
        f"*pending* while a group it reads has fewer than {MIN_SEEDS} finished seeds, and *not "
        "testable at this scale* when the runs it needs did not learn measurably at their "
        "budget (final against step-0 evaluations of the same seeds, compared as two groups "
        "rather than paired) or when it is about a budget or a baseline "
        "that was not run at this scale. Where PAPER_NOTES.md words a claim beyond what the "
        "paper says, the claim below is the paper's, and the section says what differs.",
        "",
        "## Verdicts",
        "",
        *summary,
        "",
    ]
    for c in claims:
        parts += [f"## Claim {c.number}", "", f"> {c.statement}", ""]
        parts += [f"**Verdict: {c.verdict}** ({c.why}).", ""]
        for block in c.evidence:
            parts += [block, ""]
        for artefact in c.artefacts:
            if ctx.plan.sweeps[artefact].kind != "table":
                parts += [f"![{artefact}](reproduction/{artefact}.png)", ""]
    parts += ["## Table 1, ours beside the paper's", "", to_markdown(table, title=False), ""]
    parts += [
        "## The base learner against a peer (Stable-Baselines3 A2C)",
        "",
        "Our A2C and Stable-Baselines3's A2C with identical settings (mpac/peers/sb3.py: same "
        "envs and preprocessing, network, Adam, n-step returns, coefficients, budget) and the "
        "same evaluation. No detectable difference is what a correct base learner should show. "
        "Each comparison is at 95%, so one score differing while the others of the same runs do "
        "not is weak evidence of a difference.",
        "",
        *[block + "\n" for block in peer_section(ctx)],
    ]
    parts += [
        "## Where ours differ from the paper, as far as we can tell",
        "",
        "- ALE runs have a small fraction of the paper's budget, so their scores are those of "
        "early learning and are not comparable with Table 1's 10M-step numbers.",
        "- The multipliers stay small at the paper's lambda learning rate (1e-4, from 0): the "
        f"largest each reached in any Pendulum run is {largest_lambdas(ctx)}. A constraint that "
        "does not bind (entropy, in all but a few epochs) leaves lambda at 0, "
        "and a small lambda weighs little against the policy gradient, so M-PAC's curves can "
        "track A2C's closely (runs of one seed share env seeds and initial weights).",
        "- Pendulum learns from reward x 0.1 (`env.hparams.reward_scale`), a choice not in the "
        "paper (paper/CHOICES.md): without it our A2C does not learn Pendulum with the paper's "
        "settings. Returns are reported unscaled.",
        "- Demonstrations come from an A2C expert trained by the workflow at the artefact's "
        "scale, not from the paper's human player on Ms. Pac-Man (paper/DEMONSTRATIONS.md). "
        f"The experts' final evaluation (mean ± std over episodes): {experts(ctx)}.",
        "- Every other open point of the paper, and our choice for it, is in paper/CHOICES.md.",
        "",
        "## Runs behind this report",
        "",
        inventory(ctx),
        "",
        f"Code versions of the runs (commit, number of runs): {code_versions(ctx)}.",
        "",
    ]
    return "\n".join(parts)


def make_report(
    out: str | Path = "paper/REPRODUCTION.md",
    results: str | Path = "results",
    sweeps: str | Path = "sweeps",
    published: str | Path = "paper/published_table1.csv",
) -> list[Path]:
    """Write the report and its figures (``<out dir>/reproduction/*.png``); returns the paths."""
    out = Path(out)
    ctx = load_context(results, sweeps)
    pub = load_published(published)
    claims = [make(ctx) for make in CLAIMS] + [claim_ale(ctx, pub)]
    figures = draw_figures(ctx, out.parent / "reproduction")
    text = render(ctx, claims, pub)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(text)
    tmp.replace(out)
    return [out, *figures]
