"""The claims of ``claims.yaml`` and the declarations they are made of, each with what it computes:
**measures** read runs and give numbers (:meth:`Measure.measure`; a claim names each by a key, its
*fact*); **checks** read facts and give rows in a state of :data:`SCALE` (:meth:`Check.judge`); a
**part** quotes one statement and names its checks (one that is ``ours`` never decides the
verdict); a failing **gate** leaves a claim not tested, a failing **caveat** lowers its
confidence. :mod:`.verdicts` makes each claim's verdict of them.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from omegaconf import OmegaConf

from mpac.plan.check import PLACEHOLDER_DEMOS, entropy_bound
from mpac.plan.sweeps import REPRODUCTION, Cell, Plan, train_overrides
from mpac.report import scores as sc
from mpac.report.runs import Run, RunSet, read_run
from mpac.report.scores import BETTER, IDENTICAL, WORSE
from mpac.report.stats import Estimate, bootstrap_ci, iqm_ci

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


@dataclass(frozen=True)
class Group:
    """The runs (seeds) of one variant of one artefact's sweep, on one env."""

    artefact: str
    variant: str
    env: str = "pendulum"


@dataclass
class Context:
    """Every sweep's runs at its reproduction scale (or at ``at``), and the published Table 1."""

    plan: Plan
    results: Path
    runsets: dict[str, dict[tuple[str, str], RunSet]]
    published: Any = None
    at: str = REPRODUCTION

    def of(self, g: Group) -> RunSet:
        return self.runsets[g.artefact][(g.env, g.variant)]

    def scale(self, artefact: str) -> str:
        return self.plan.scale_of(artefact, self.at)


def pending(groups: list[RunSet]) -> list[dict[str, Any]]:
    """The groups with fewer than MIN_SEEDS finished runs."""
    return [{"env": g.env, "variant": g.variant.id, "n": g.n, "seeds": len(g.seeds)}
            for g in groups if g.n < sc.MIN_SEEDS]  # fmt: skip


# --- measures: each reads runs and gives numbers ------------------------------------------------


class Measure:
    def measure(self, ctx: Context) -> Any:
        raise NotImplementedError

    def groups_read(self, ctx: Context) -> list[Group]:
        """The groups that leave the claim pending while they have too few runs."""
        return groups_in(self)


@dataclass(frozen=True)
class Compare(Measure):
    """X against Y on one score (worded by ``score_text`` in ``templates/report.md.j2``); without
    Y, X's final evaluations against the same runs' step-0 ones (did X learn at all)."""

    x: Group
    y: Group | None = None
    score: str = "area_all"
    x_name: str = ""
    y_name: str = ""

    def measure(self, ctx: Context) -> sc.Compared:
        x = ctx.of(self.x)
        if self.y is None:  # final against step-0 evaluations of the same runs: paired by run
            return sc.learned(x, self.x_name)
        score = (sc.final_score if self.score == "final_score"
                 else sc.area(self.score.removeprefix("area_")))  # fmt: skip
        return sc.compared(x, ctx.of(self.y), score, self.x_name, self.y_name)


@dataclass(frozen=True)
class Compares(Measure):
    rows: tuple[Compare, ...]

    def measure(self, ctx: Context) -> Any:
        return [row.measure(ctx) for row in self.rows]


class Aside(Compares):
    """Comparisons on another env, each side named with its env; pending on their own (never
    making the claim pending)."""

    def groups_read(self, ctx: Context) -> list[Group]:
        return []

    def measure(self, ctx: Context) -> dict[str, Any]:
        short = pending([ctx.of(g) for g in groups_in(self.rows)])
        if short:
            return {"pending": short, "rows": []}

        def named(row: Compare) -> Compare:
            y = f"{ctx.of(row.y).variant.label}, {row.y.env}" if row.y else ""
            x = f"{ctx.of(row.x).variant.label}, {row.x.env}"
            return dataclasses.replace(row, x_name=row.x_name or x, y_name=row.y_name or y)

        return {"pending": [], "rows": [named(row).measure(ctx) for row in self.rows]}


@dataclass(frozen=True)
class EachEnv(Measure):
    """One comparison of variants ``x`` and ``y`` per env of an artefact (``{env}`` in a name)."""

    artefact: str
    x: str
    y: str | None = None
    score: str = "final_score"
    x_name: str = ""
    y_name: str = ""

    def rows(self, ctx: Context) -> tuple[Compare, ...]:
        return tuple(Compare(Group(self.artefact, self.x, env),
                             None if self.y is None else Group(self.artefact, self.y, env),
                             self.score, self.x_name.format(env=env), self.y_name.format(env=env))
                     for env in ctx.plan.sweeps[self.artefact].envs)  # fmt: skip

    def measure(self, ctx: Context) -> list[sc.Compared]:
        return [row.measure(ctx) for row in self.rows(ctx)]

    def groups_read(self, ctx: Context) -> list[Group]:
        return groups_in(self.rows(ctx))


def lambda_follows_violation(run: Run, pref: str) -> tuple[int, int]:
    """(agreeing epochs, epochs with a violation off its threshold): projected gradient ascent
    raises lambda while the epoch's constraint exceeds the threshold and lowers it (to no less
    than 0) while it is below."""
    lam, value, threshold = (run.metrics[f"{k}/{pref}"].to_numpy(dtype=np.float64)
                             for k in ("lambda", "violation", "threshold"))  # fmt: skip
    now, before, value, threshold = lam[1:], lam[:-1], value[1:], threshold[1:]
    # an idle multiplier (at 0 with its constraint met) agrees whatever the rule: not counted
    idle = (value < threshold) & (now == 0.0) & (before == 0.0)
    in_play = ~np.isnan(value) & (value != threshold) & ~idle
    delta = now - before
    agree = np.where(value > threshold, delta > 0, (delta < 0) | (now == 0.0))
    return int((agree & in_play).sum()), int(in_play.sum())


def constraint_over_training(run: Run, pref: str, tolerance: float) -> dict[str, Any]:
    """One run's constraint: epochs within threshold * (1 + tolerance), the first epoch after
    which it stays within, whether lambda engaged (rose above 0 in a violated epoch), the epochs
    with lambda above 0, and whether lambda returned to 0 after it first left it."""
    m = run.trained
    lam_all = run.metrics[f"lambda/{pref}"].to_numpy(dtype=np.float64)
    lam, value, threshold = (m[f"{k}/{pref}"].to_numpy(dtype=np.float64)
                             for k in ("lambda", "violation", "threshold"))  # fmt: skip
    epochs = m["epoch"].to_numpy()
    within = value <= threshold * (1 + tolerance)
    outside = np.flatnonzero(~within)
    first = outside[-1] + 1 if len(outside) else 0  # within from here to the end
    rose = np.diff(lam_all)[-len(lam) :] > 0 if len(lam) else np.array([], dtype=bool)
    left = np.flatnonzero(lam_all > 0)
    return {"within": int(within.sum()), "epochs": len(within),
            "settled": int(epochs[first]) if first < len(epochs) else None,
            "engaged": bool(np.any(rose & (lam > 0) & (value > threshold))),
            "active": int((lam > 0).sum()),
            "returned": bool(len(left) and (lam_all[left[0] :] == 0).any())}  # fmt: skip


def constraint_stats(g: RunSet, pref: str, tolerance: float) -> dict[str, Any]:
    """One group's constraint: at its end (the IQM over the last 10% of evaluations, the runs
    that meet it there), lambda's agreement with its rule, and over training, summed over runs."""
    final_value = sc.scores(g, sc.column_window(f"violation/{pref}"))
    threshold = g.threshold(pref)
    counts = [lambda_follows_violation(r, pref) for r in g.runs.values()]
    over = [constraint_over_training(r, pref, tolerance) for r in g.runs.values()]
    total = {k: sum(o[k] for o in over)
             for k in ("within", "epochs", "engaged", "active", "returned")}  # fmt: skip
    settled = [o["settled"] for o in over if o["settled"] is not None]
    epochs = total["epochs"]
    return {
        "group": g.variant.label, "preference": pref, "threshold": threshold,
        "final_value": iqm_ci(final_value),
        "met": int((final_value <= threshold * (1 + tolerance)).sum()), "n": g.n,
        "final_lambda": iqm_ci(sc.scores(g, sc.column_window(f"lambda/{pref}"))),
        "agree": sum(c[0] for c in counts), "total": sum(c[1] for c in counts),
        "returned": total["returned"], "within": total["within"], "epochs": epochs,
        "within_share": total["within"] / max(epochs, 1),
        "settled": float(np.median(settled)) if settled else None,
        "settled_runs": len(settled), "engaged": total["engaged"],
        "active_share": total["active"] / max(epochs, 1),
    }  # fmt: skip


@dataclass(frozen=True)
class Constraints(Measure):
    """Per group and preference (``prefs``, or all): the constraint over training and at its end."""

    groups: tuple[Group, ...]
    tolerance: float = CONSTRAINT_TOLERANCE
    prefs: tuple[str, ...] = ()

    def measure(self, ctx: Context) -> dict[str, Any]:
        rows, seen = [], {}
        for g in map(ctx.of, self.groups):
            for pref in (p for p in g.variant.preferences
                         if g.n and (not self.prefs or p in self.prefs)):  # fmt: skip
                # two groups whose runs are one set, seed for seed, are counted once
                key = (pref, g.fingerprint(f"lambda/{pref}", f"violation/{pref}"))
                same_as = seen.setdefault(key, g.variant.label)
                rows.append(constraint_stats(g, pref, self.tolerance)
                            | {"same_as": None if same_as == g.variant.label else same_as})
        counted = [r for r in rows if r["same_as"] is None]
        pooled = {k: sum(r[k] for r in counted) for k in ("met", "agree", "total")}
        return {"tolerance": self.tolerance, "rows": rows, **pooled,
                "pairs": sum(r["n"] for r in counted)}  # fmt: skip


@dataclass(frozen=True)
class LambdaWeight(Measure):
    """Per preference: the epoch where the seed mean of lambda * d is largest against the
    entropy term entropy_coef * H (``loss/entropy`` is H), both terms there, and that epoch's
    share of training."""

    group: Group
    prefs: tuple[str, ...]
    entropy_coef: float = 0.1  # the paper's A2C entropy factor (and our config's)

    def measure(self, ctx: Context) -> dict[str, Any]:
        runs = [r.trained for r in ctx.of(self.group).runs.values()]
        out = {}
        for pref in self.prefs:
            out[pref] = {"ratio": math.nan, "term": math.nan, "entropy": math.nan, "epoch": None}
            if not runs or any("loss/entropy" not in r for r in runs):
                continue
            term = np.mean([(r[f"lambda/{pref}"] * r[f"violation/{pref}"]).to_numpy()
                            for r in runs], 0)  # fmt: skip
            entropy = self.entropy_coef * np.mean([r["loss/entropy"].to_numpy() for r in runs], 0)
            ratio = term / entropy
            if np.isnan(ratio).all():
                continue
            top = int(np.nanargmax(ratio))
            out[pref] = {"ratio": float(ratio[top]), "term": float(term[top]),
                         "entropy": float(entropy[top]), "epoch": int(runs[0]["epoch"].iloc[top]),
                         "lambda": float(np.mean([r[f"lambda/{pref}"].max() for r in runs])),
                         "at": (top + 1) / len(ratio)}  # fmt: skip
        return {"entropy_coef": self.entropy_coef, "prefs": out}


@dataclass(frozen=True)
class LambdaGaps(Measure):
    """lambda_a - lambda_b over the first and last 10% of evaluations, and how each changes from
    its first 10% to its last (``b_fall``: first minus last of b; ``a_rise``: last minus first
    of a)."""

    group: Group
    a: str
    b: str

    def measure(self, ctx: Context) -> dict[str, Any]:
        group = ctx.of(self.group)

        def window(pref: str, last: bool) -> np.ndarray:
            return sc.scores(group, sc.column_window(f"lambda/{pref}", last=last))

        a, b = self.a, self.b
        found: dict[str, Any] = {
            "a": a, "b": b,
            "early": bootstrap_ci(window(a, False) - window(b, False)),
            "late": bootstrap_ci(window(a, True) - window(b, True)),
            "b_fall": bootstrap_ci(window(b, False) - window(b, True)),
            "a_rise": bootstrap_ci(window(a, True) - window(a, False)),
        }  # fmt: skip
        curves = [r.metrics.set_index("env_steps")[f"lambda/{a}"] for r in group.runs.values()]
        if not curves:
            return found | {"peak": None, "peak_step": None, "last_step": None, "end": None}
        mean = np.mean(np.vstack([c.to_numpy(dtype=np.float64) for c in curves]), axis=0)
        steps, peak = curves[0].index.to_numpy(), int(np.argmax(mean))
        return found | {"peak": float(mean[peak]), "peak_step": int(steps[peak]),
                        "last_step": int(steps[-1]), "end": float(np.mean(window(a, True))),
                        "b_end": float(np.mean(window(b, True)))}  # fmt: skip


@dataclass(frozen=True)
class LargestLambda(Measure):
    groups: tuple[Group, ...]
    pref: str

    def measure(self, ctx: Context) -> dict[str, Any]:
        groups = [ctx.of(g) for g in self.groups]
        peaks = [float(r.metrics[f"lambda/{self.pref}"].max())
                 for g in groups for r in g.runs.values()]  # fmt: skip
        return {"value": max(peaks, default=math.nan), "left_zero": sum(p > 0 for p in peaks),
                "runs": len(peaks), "labels": [g.variant.label for g in groups]}  # fmt: skip


def expert_summary(results: Path, env: str, scale: str) -> dict | None:
    run, _ = read_run(results / scale / "experts" / env, seed=0)
    return run.summary if run else None


@dataclass(frozen=True)
class ExpertBeside(Measure):
    """The expert behind an env's demonstrations, beside the final-evaluation IQM of a group."""

    env: str
    artefact: str
    group: Group

    def measure(self, ctx: Context) -> dict[str, Any] | None:
        s = expert_summary(ctx.results, self.env, ctx.scale(self.artefact))
        if s is None:
            return None
        against = iqm_ci(ctx.of(self.group).final_scores()).mean
        return {"score": float(s["final_score"]), "std": float(s["final_score_std"]),
                "episodes": s["budget"]["eval_episodes"], "against": against,
                "better": s["final_score"] > against}  # fmt: skip


@functools.cache
def _entropy_bound(overrides: tuple[str, ...]) -> tuple[float, int] | None:
    """Compose the config as mpac.train would (a tenth of a second; once per report)."""
    from mpac.config import compose_config  # Hydra: only where a bound is asked for

    return entropy_bound(compose_config([*overrides, "run_dir=report-check"]))


@dataclass(frozen=True)
class EntropyBound(Measure):
    """Per env: the entropy threshold of ``variant``'s config against log |A| of its actions."""

    artefact: str
    variant: str

    def measure(self, ctx: Context) -> dict[str, Any]:
        sweep = ctx.plan.sweeps[self.artefact]
        scale, variant, envs = sweep.reproduce_at, sweep.variant(self.variant), {}
        demos = PLACEHOLDER_DEMOS if variant.needs_demos else None
        for env in sweep.envs:
            cell = Cell(env, variant, sweep.seeds[scale][0])
            found = _entropy_bound(tuple(train_overrides(cell, scale, ctx.plan.budget(env, scale),
                                                         demos)))  # fmt: skip
            if found is not None:
                threshold, actions = found
                bound = math.log(actions)
                envs[env] = {"threshold": threshold, "actions": actions, "bound": bound,
                             "binds": threshold < bound}  # fmt: skip
        return {"envs": envs, "unbound": [e for e, b in envs.items() if not b["binds"]]}


@dataclass(frozen=True)
class PublishedTally(Measure):
    """The paper's own Table 1: M-PAC against the better of its A2C and PPO columns."""

    def measure(self, ctx: Context) -> dict[str, Any]:
        rows = []
        for _, row in ctx.published.iterrows():
            a2c, ppo = row["mpac_paper_a2c"], row["mpac_paper_ppo"]
            best, best_by = (a2c, "A2C") if float(a2c) >= float(ppo) else (ppo, "PPO")
            rows.append({"game": row["game"], "mpac": str(row["mpac_paper_mpac"]),
                         "best": str(best), "best_by": best_by,
                         "rel": float(row["mpac_paper_mpac"]) / float(best) - 1})  # fmt: skip
        higher = sum(r["rel"] > 0 for r in rows)
        closest = max((r for r in rows if r["rel"] <= 0), key=lambda r: r["rel"], default=None)
        tie = (f"{closest['game']} ({closest['mpac']} against {closest['best_by']}'s "
               f"{closest['best']})" if closest else "none")  # fmt: skip
        return {"rows": rows, "higher": higher, "lower": len(rows) - higher, "tie": tie}


# --- checks: each reads facts and gives rows in a state of SCALE --------------------------------


def row(label: str, state: str, reason: str, effect: Estimate | None = None, **more: Any) -> dict:
    """One checked statement: what it is about, its state, why in a word, its effect and
    ``norm`` (the effect on a scale shared by every row of the summary figure)."""
    effect = {} if effect is None else {"effect": dataclasses.asdict(effect)}
    return {"label": label, "state": state, "reason": reason, **more, **effect}


def normalised(e: Estimate, unit: float, margin: float | None = None) -> dict[str, Any] | None:
    if not unit or math.isnan(unit) or not e.has_interval:
        return None
    return {"mean": e.mean / unit, "low": e.low / unit, "high": e.high / unit,
            "margin": None if margin is None else margin / unit}  # fmt: skip


def compared_row(c: sc.Compared, weight: dict[str, Any] | None = None) -> dict[str, Any]:
    """A superiority test as a row: paired where the groups share seeds. ``weight``: the
    LambdaWeight fact of the preferences compared (none of which acted: inconclusive)."""
    label, pr = f"{c.comparison.x} vs {c.comparison.y}", c.paired
    if pr is None:  # unpaired: rliable's P(X > Y) decides
        state = {BETTER: REPRODUCED, WORSE: CONTRADICTED}.get(c.relation, INCONCLUSIVE)
        return row(label, state, c.relation, c.comparison.poi, score=c.comparison.score,
                   test="P(X > Y)", relation=c.relation)  # fmt: skip
    unit = pr.margin / sc.MARGIN_SHARE if pr.margin else math.nan
    common = {"score": c.comparison.score, "test": "median paired difference", "p": pr.p,
              "relation": c.relation, "same": pr.same, "margin": pr.margin,
              "norm": normalised(pr.diff, unit, pr.margin),
              "weak": c.relation in (BETTER, WORSE) and pr.p > 0.05}  # fmt: skip
    if c.relation == IDENTICAL:
        return row(label, INCONCLUSIVE, "identical curves: the preference never acted",
                   pr.diff, **common)  # fmt: skip
    acted = weight is None or any(w["ratio"] >= MIN_WEIGHT for w in weight["prefs"].values())
    if not acted:
        return row(label, INCONCLUSIVE, "the preference never acted", pr.diff, **common)
    if c.relation == BETTER:
        return row(label, REPRODUCED, "better", pr.diff, **common)
    if c.relation == WORSE:
        return row(label, CONTRADICTED, "worse", pr.diff, **common)
    if pr.diff.has_interval and pr.diff.high < pr.margin:
        return row(label, CONTRADICTED, "no gain as large as the margin", pr.diff, **common)
    return row(label, INCONCLUSIVE, "interval too wide to rule a gain out", pr.diff, **common)


def interval_row(label: str, e: Estimate, unit: float | None, why: tuple[str, str]) -> dict:
    """Above 0 reproduces, below 0 contradicts, an interval that holds 0 is inconclusive."""
    norm = normalised(e, unit) if unit else None
    if e.has_interval and e.low > 0:
        return row(label, REPRODUCED, why[0], e, norm=norm)
    if e.has_interval and e.high < 0:
        return row(label, CONTRADICTED, why[1], e, norm=norm)
    return row(label, INCONCLUSIVE, "interval holds 0", e, norm=norm)


def under_control(r: dict[str, Any]) -> bool:
    """The constraint settled within threshold and is met at the end, in a majority of runs."""
    return 2 * r["settled_runs"] > r["n"] and 2 * r["met"] > r["n"]


def constraint_row(r: dict[str, Any], tolerance: float) -> dict[str, Any]:
    label, v = f"{r['group']}: {r['preference']}", r["final_value"]
    limit = r["threshold"] * (1 + tolerance)
    transient = {k: r[k] for k in ("within_share", "settled", "settled_runs", "met", "n",
                                   "threshold", "same_as")}  # fmt: skip
    norm = normalised(Estimate(limit - v.mean, limit - v.high, limit - v.low, v.n), r["threshold"])
    if under_control(r):
        return row(label, REPRODUCED, "settles and is met at the end", v, norm=norm, **transient)
    if v.has_interval and v.low > limit:
        return row(label, CONTRADICTED, "violated at the end", v, norm=norm, **transient)
    return row(label, INCONCLUSIVE, "not settled in most runs", v, norm=norm, **transient)


def lambda_name(pref: str) -> str:
    return {"gail": "lambda_GAIL", "reference": "lambda_reference"}.get(pref, f"lambda_{pref}")


class Check:
    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        raise NotImplementedError


@dataclass(frozen=True)
class OnFact(Check):
    fact: str


@dataclass(frozen=True)
class Faster(Check):
    """X better than Y, paired; no detectable difference contradicts only when the interval rules
    out a gain as large as the margin. Identical arms, or a preference whose lambda * d never
    reached MIN_WEIGHT (``acted``: per fact, its LambdaWeight fact or ""), are inconclusive."""

    facts: tuple[str, ...]
    acted: tuple[str, ...] = ()

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        out = []
        for key, weight in zip(self.facts, self.acted or ("",) * len(self.facts), strict=True):
            found = facts[key]
            rows = found["rows"] if isinstance(found, dict) else [found]  # an Aside holds a list
            out += [compared_row(r, facts[weight] if weight else None) for r in rows]
        return out


class NotWorse(OnFact):
    """Non-inferiority: the interval of the median paired difference above minus the margin."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        out = []
        for found in facts[self.fact]:
            pr, label = found.paired, f"{found.comparison.x} vs {found.comparison.y}"
            if pr is None or found.relation == IDENTICAL:
                reason = "identical curves" if pr is not None else "unpaired"
                out.append(row(label, INCONCLUSIVE, reason, pr.diff if pr else None))
                continue
            state, reason = (REPRODUCED, "within the margin") if pr.non_inferior else (
                (CONTRADICTED, "worse by more than the margin") if pr.diff.high < -pr.margin
                else (INCONCLUSIVE, "interval too wide"))  # fmt: skip
            unit = pr.margin / sc.MARGIN_SHARE
            out.append(row(label, state, reason, pr.diff, p=pr.p, margin=pr.margin,
                           score=found.comparison.score, test="median paired difference",
                           norm=normalised(pr.diff, unit, -pr.margin)))  # fmt: skip
        return out


class Respected(OnFact):
    """Each constraint settles within threshold (+ tolerance) and is met at the end in a majority
    of runs; contradicted where the final value's interval lies above it."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        found = facts[self.fact]
        return [constraint_row(r, found["tolerance"]) for r in found["rows"] if not r["same_as"]]


@dataclass(frozen=True)
class UnderControl(OnFact):
    """The constraints ``prefs`` settle and are met at the end (as :class:`Respected`)."""

    prefs: tuple[str, ...]

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        found = facts[self.fact]
        return [constraint_row(r, found["tolerance"]) for r in found["rows"]
                if r["preference"] in self.prefs]  # fmt: skip


class Follows(OnFact):
    """Lambda moved as projected gradient ascent says in MIN_SHARE of the epochs in play."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        distinct = [r for r in facts[self.fact]["rows"] if not r["same_as"]]
        rows = [r for r in distinct if r["engaged"]]
        idle = [f"{r['group']}: {r['preference']}" for r in distinct if not r["engaged"]]
        if not rows:
            return [row("every multiplier", INCONCLUSIVE, "no multiplier engaged", idle=idle)]
        hits, total = sum(r["agree"] for r in rows), sum(r["total"] for r in rows)
        low = min((r for r in rows if r["total"]), key=lambda r: r["agree"] / r["total"],
                  default=None)  # fmt: skip
        lowest = None if low is None else {
            "cell": f"{low['group']}: {low['preference']}", "agree": low["agree"],
            "total": low["total"]}  # fmt: skip
        share = hits / max(total, 1)
        state = REPRODUCED if share >= MIN_SHARE else CONTRADICTED
        return [row("the multipliers that engaged", state, f"{share:.1%} of epochs in play",
                    hits=hits, total=total, share=share, idle=idle, lowest=lowest)]  # fmt: skip


@dataclass(frozen=True)
class EarlyGain(Check):
    """X better than Y early, and by more early than late."""

    early: str
    late: str

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        early, late = facts[self.early], facts[self.late]
        first = compared_row(early)
        if early.paired is not None and late.paired is not None:
            g_early, g_late = early.paired.diff.mean, late.paired.diff.mean
        else:  # unpaired: the IQM gaps
            g_early = early.comparison.x_iqm.mean - early.comparison.y_iqm.mean
            g_late = late.comparison.x_iqm.mean - late.comparison.y_iqm.mean
        if first["state"] == REPRODUCED and not g_early > g_late:
            first.update(state=CONTRADICTED, reason="the gain early is not larger than late")
        return [first | {"gap_early": g_early, "gap_late": g_late}]


class EndsAbove(OnFact):
    """lambda_a above lambda_b over the last 10% (the interval of their gap above 0)."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        g = facts[self.fact]
        label = f"{lambda_name(g['a'])} - {lambda_name(g['b'])}, last 10%"
        unit = abs(g.get("b_end") or 0)
        return [interval_row(label, g["late"], unit, ("ends above", "ends below"))]


class Climbs(OnFact):
    """lambda_a over the last 10% above its own first 10% (interval above 0)."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        g = facts[self.fact]
        label = f"{lambda_name(g['a'])}, last 10% - first 10%"
        return [interval_row(label, g["a_rise"], abs(g.get("peak") or 0), ("climbs", "falls"))]


@dataclass(frozen=True)
class UsedEarly(OnFact):
    """lambda_b above lambda_a over the first 10%, and b's lambda * d (the LambdaWeight
    ``weight``) peaks in the first tenth of training."""

    weight: str

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        g = facts[self.fact]
        w, gap = facts[self.weight]["prefs"][g["b"]], g["early"]
        above = Estimate(-gap.mean, -gap.high, -gap.low, gap.n)  # b above a: -(a - b)
        label = f"{lambda_name(g['b'])} - {lambda_name(g['a'])}, first 10%"
        found = interval_row(label, above, None, ("above", "below"))
        found |= {"peak_epoch": w["epoch"], "peak_at": w.get("at"), "peak_ratio": w["ratio"]}
        if found["state"] == REPRODUCED and not (w.get("at") or 1) <= EARLY:
            found.update(state=CONTRADICTED, reason="its weight peaks later")
        return [found]


@dataclass(frozen=True)
class UsedThroughout(OnFact):
    """``pref``'s lambda above 0 in MIN_SHARE of epochs; inconclusive where it never acted."""

    pref: str
    weight: str

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        rows = [r for r in facts[self.fact]["rows"] if r["preference"] == self.pref]
        share = rows[0]["active_share"] if rows else math.nan
        label = f"{lambda_name(self.pref)} above 0"
        if share >= MIN_SHARE:
            return [row(label, REPRODUCED, "throughout", share=share)]
        if facts[self.weight]["prefs"][self.pref]["ratio"] < MIN_WEIGHT:
            return [row(label, INCONCLUSIVE, "the preference never acted", share=share)]
        return [row(label, CONTRADICTED, "not throughout", share=share)]


@dataclass(frozen=True)
class Controls(Check):
    """``pref``'s lambda * d reaches MIN_WEIGHT of the entropy term and its constraint is then
    under control (as :class:`Respected`); inconclusive where it never acted."""

    weight: str
    pref: str
    constraints: str

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        w = facts[self.weight]["prefs"][self.pref]
        rows = [r for r in facts[self.constraints]["rows"] if r["preference"] == self.pref]
        label = f"{lambda_name(self.pref)}: lambda * d / entropy term, and its constraint"
        more = {"ratio": w["ratio"], "epoch": w["epoch"], "term": w["term"],
                "entropy": w["entropy"], "settles": bool(rows) and all(map(under_control, rows))}
        if not w["ratio"] >= MIN_WEIGHT:
            return [row(label, INCONCLUSIVE, "the preference never acted", **more)]
        state = REPRODUCED if more["settles"] else CONTRADICTED
        return [row(label, state, "controls" if more["settles"] else "does not settle", **more)]


class StaysZero(OnFact):
    """The LargestLambda ``fact`` is 0: the multiplier never left 0."""

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        found = facts[self.fact]
        state = REPRODUCED if found["value"] == 0.0 else CONTRADICTED
        reason = "never left 0" if state == REPRODUCED else f"left 0 in {found['left_zero']} runs"
        return [row(f"largest lambda in {found['runs']} runs", state, reason,
                    largest=found["value"], left_zero=found["left_zero"])]  # fmt: skip


@dataclass(frozen=True)
class AtScale(Check):
    """The artefact was run at the paper's budget."""

    artefact: str
    scale: str = "paper"

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        scale = ctx.scale(self.artefact)
        state = REPRODUCED if scale == self.scale else NOT_TESTED
        return [row(f"{self.artefact} at the paper's budget", state, f"{scale} scale",
                    scale=scale)]  # fmt: skip


@dataclass(frozen=True)
class AleTally(OnFact):
    """Per game M-PAC beats, ties or loses against both our A2C (rerun, compared paired) and the
    paper's PPO (quoted, against the interval of M-PAC's mean): it beats them when better than
    both, loses when worse than either, and ties otherwise; the counts must be the paper's."""

    artefact: str
    variant: str
    expected: tuple[tuple[str, int], ...]

    def judge(self, facts: dict[str, Any], ctx: Context) -> list[dict]:
        outcomes = []
        for env, a2c in zip(ctx.plan.sweeps[self.artefact].envs, facts[self.fact], strict=True):
            mpac = bootstrap_ci(ctx.of(Group(self.artefact, self.variant, env)).final_scores())
            ppo = float(ctx.published.loc[env, "mpac_paper_ppo"])
            outcomes.append("loses" if a2c.relation == WORSE or mpac.high < ppo else
                            "beats" if a2c.relation == BETTER and mpac.low > ppo else "ties")
        expected = dict(self.expected)
        tally = {o: outcomes.count(o) for o in expected}
        state = REPRODUCED if tally == expected else CONTRADICTED
        reason = "as the paper" if state == REPRODUCED else "not as the paper"
        return [row("games beaten, tied, lost", state, reason, found=tally, expected=expected,
                    games=outcomes)]  # fmt: skip


# --- claims -------------------------------------------------------------------------------------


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
    facts: dict[str, Measure]
    parts: tuple[Part, ...]
    figures: tuple[str, ...]
    gates: tuple[Check, ...] = ()
    caveats: tuple[Check, ...] = ()
    rule_change: str = ""  # what moved its verdict since the previous rules (the appendix)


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
    """Each mapping of the YAML list at ``path`` as a ``kind``; ``!Name`` tags a measure or a
    check of this module."""
    return tuple(declared(kind, found) for found in yaml.load(path.read_text(), Loader))


class Loader(yaml.SafeLoader):
    def construct_declared(self, node: yaml.MappingNode) -> Any:
        return declared(DECLARATIONS[node.tag[1:]], self.construct_mapping(node, deep=True))


def _kinds(base: type) -> list[type]:
    return [kind for sub in base.__subclasses__() for kind in (sub, *_kinds(sub))]


DECLARATIONS = {kind.__name__: kind for kind in (*_kinds(Measure), *_kinds(Check))}
for _name in DECLARATIONS:
    Loader.add_constructor(f"!{_name}", Loader.construct_declared)

CLAIMS: tuple[Claim, ...] = load_declared(Path(__file__).with_name("claims.yaml"), Claim)
