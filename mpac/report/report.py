"""The reproduction report, ``paper/REPRODUCTION.md``, and beside it in ``reproduction/`` the
figures, ``claims.json``, ``robustness.json`` and ``captions.rst`` (for Snakemake's HTML report).
It holds no timestamp: rebuilt from the same runs it is the same file.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

from mpac.plan.sweeps import FIGURE_KINDS, describe_budget
from mpac.report import claims as cl
from mpac.report import figures, holding, precision, render, verdicts
from mpac.report.runs import left_out_notes
from mpac.report.scores import IDENTICAL_SHARE, MARGIN_SHARE, MIN_SEEDS
from mpac.report.stats import false_positive_rate
from mpac.report.study import study
from mpac.report.table import beside_sections, build_table1, section, to_markdown
from mpac.runio import write_text

PREVIOUS = Path("paper/claims_previous_rules.json")  # the verdicts of the rules before these
BEFORE_RERUN = Path("paper/claims_before_rerun.json")  # the runs before the rerun, same rules
# the verdicts before the ALE M-PAC runs with conserve were remade (its KL in fp32)
BEFORE_REMAKE = Path("paper/claims_before_remake.json")


def execution(summary: dict, config: dict | None) -> str:
    """How a run was executed: its precision (recorded since precision follows the machine;
    before, its config named it) and, where recorded, the CPU model and SIMD level."""
    precision = summary.get("precision") or (config or {}).get("precision", "fp32")
    machine = summary.get("machine", {})
    if "cpu_model" in machine:
        return f"{precision} on {machine['cpu_model']} ({machine['simd']})"
    return f"{precision} (CPU not recorded)"


def provenance(ctx: cl.Context) -> dict[str, Any]:
    """What the report was made from: runs per artefact, code versions, resumed runs, how runs
    were executed, experts, and the largest multiplier each preference reached on Pendulum at
    the paper's lambda lr."""
    runs = {r.path: r for g in ctx.runsets.values() for rs in g.values() for r in rs.runs.values()}
    inventory = [{"artefact": name, "scale": sweep.reproduce_at,
                  "budget": describe_budget(sweep.budgets[sweep.reproduce_at]),
                  "done": sum(g.n for g in ctx.runsets[name].values()),
                  "wanted": sum(len(g.seeds) for g in ctx.runsets[name].values()),
                  "left_out": left_out_notes(list(ctx.runsets[name].values()))}
                 for name, sweep in ctx.plan.sweeps.items()]  # fmt: skip
    versions: Counter[str] = Counter()
    resumed: dict[str, list[int]] = {}
    executed: dict[tuple[str, str], Counter[str]] = {}  # (scale, env) -> {how: runs}
    for path, r in sorted(runs.items()):
        versions[str(r.summary.get("code_version", "unknown")).split("-")[0]] += 1  # the commit
        how = executed.setdefault((path.parents[3].name, path.parents[1].name), Counter())
        how[execution(r.summary, r.config)] += 1
        if r.summary.get("resumed"):
            where = f"{path.parents[3].name}/{path.parents[1].name}/{path.parent.name}"
            resumed.setdefault(where, []).append(r.seed)
    largest: dict[str, tuple[float, str]] = {}
    for g in (rs for groups in ctx.runsets.values() for (env, _), rs in groups.items()
              if env == "pendulum"):  # fmt: skip
        if any(o.startswith(("algo.lambda_lr=", "algo.multiplier=")) for o in g.variant.overrides):
            continue  # a reading of the learning rate or of the update itself
        for r in g.runs.values():
            for pref in g.variant.preferences:
                value = float(r.metrics[f"lambda/{pref}"].max())
                if value > largest.get(pref, (-math.inf, ""))[0]:
                    largest[pref] = (value, f"{g.variant.label}, seed {r.seed}")
    experts = [s | {"scale": p.parents[2].name}
               for p in sorted(ctx.results.glob("*/experts/*/summary.json"))
               if (s := cl.expert_summary(ctx.results, p.parent.name,
                                                p.parents[2].name))]  # fmt: skip
    return {"inventory": inventory, "versions": versions, "resumed": resumed,
            "executed": [{"scale": scale, "env": env, "how": how}
                         for (scale, env), how in sorted(executed.items())],
            "largest": {k: {"value": v, "where": w} for k, (v, w) in sorted(largest.items())},
            "experts": experts, "runs": len(runs)}  # fmt: skip


def remade(after: list[dict[str, Any]]) -> list[dict[str, Any]] | None:
    """Against the verdicts before the latest runs were remade (:data:`BEFORE_REMAKE`): each
    claim's verdict then and now, and every check row (by part and label) whose state or effect
    moved."""
    if not BEFORE_REMAKE.exists():
        return None
    before = {c["number"]: c for c in json.loads(BEFORE_REMAKE.read_text())}
    out = []
    for new in (c for c in after if c["number"] in before):
        old = before[new["number"]]
        rows = {(i, r["label"]): r for i, part in enumerate(old["parts"])
                for check in part["checks"] for r in check["rows"]}  # fmt: skip
        moved = [{"label": b["label"], "before": a, "after": b}
                 for i, part in enumerate(new["parts"]) for check in part["checks"]
                 for b in check["rows"] if (a := rows.get((i, b["label"]))) is not None
                 and (a["state"], a.get("effect")) != (b["state"], b.get("effect"))]  # fmt: skip
        out.append({"number": new["number"], "before": old["verdict"], "after": new["verdict"],
                    "moved": moved})  # fmt: skip
    return out


def history(after: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The verdicts under the previous rules (on these runs) against today's, and the rerun:
    the previous rules on the runs before it against the same rules on these."""
    if not PREVIOUS.exists():
        return None
    previous = json.loads(PREVIOUS.read_text())
    before = json.loads(BEFORE_RERUN.read_text()) if BEFORE_RERUN.exists() else None
    rules = [{"number": new["number"], "title": new["title"], "before": old["verdict"],
              "after": new["verdict"], "rule": new["rule_change"]}
             for old, new in zip(previous, after, strict=True)]  # fmt: skip
    rerun = []
    for old, new in zip(before["claims"] if before else [], previous, strict=False):
        moved = [{"part": b["text"], "before": b["holds"], "after": a["holds"]}
                 for b, a in zip(old["parts"], new["parts"], strict=False)
                 if (b["holds"], b["untestable"]) != (a["holds"], a["untestable"])]  # fmt: skip
        rerun.append({"number": new["number"], "before": old["verdict"], "after": new["verdict"],
                      "moved": moved})  # fmt: skip
    commit = before["made_from"]["commit"][:7] if before else ""
    return {"rules": rules, "rerun": rerun, "commit": commit}


def draw(ctx: cl.Context, claims: list[dict], found: Any, held: Any, evidence: Any,
         out: Path) -> list[Path]:  # fmt: skip
    """Every figure of the report into ``out``."""
    made = [(figures.sweep_figure(sweep, ctx.runsets[name]), name)
            for name, sweep in ctx.plan.sweeps.items() if sweep.kind in FIGURE_KINDS]  # fmt: skip
    made += [(figures.summary_figure(claims), "summary"),
             (figures.constraints_figure(ctx), "constraints")]  # fmt: skip
    for artefact, variant in (("fig1b", "mpac"), ("fig2", "mpac-all")):
        group = ctx.runsets[artefact][("pendulum", variant)]
        made.append((figures.weights_figure(group), f"weights_{artefact}"))
    if found is not None:
        made.append((figures.study_figure(found), "robustness"))
    if held is not None:
        made.append((holding.figure(held), "holding"))
    if evidence is not None:
        made.append((precision.figure(evidence), "precision_ale"))
    return [figures.save_png(fig, out / f"{name}.png") for fig, name in made]


def make_report(out: str | Path = "paper/REPRODUCTION.md", results: str | Path = "results",
                sweeps: str | Path = "sweeps",
                published: str | Path = "paper/published_table1.csv") -> list[Path]:  # fmt: skip
    """Write the report and everything beside it; returns the paths written."""
    out = Path(out)
    ctx = verdicts.load_context(results, sweeps, published)
    computed = verdicts.compute_all(ctx)
    found = study(ctx, {r.number: r for r in computed})
    claims = verdicts.claims_json(computed, ctx)
    held = holding.holding(ctx)
    evidence = precision.load(ctx.results / "bench")
    figure_dir = out.parent / "reproduction"
    figure_dir.mkdir(parents=True, exist_ok=True)
    paths = draw(ctx, claims, found, held, evidence, figure_dir)
    t1 = ctx.plan.sweeps["table1"]
    table1 = build_table1(ctx.published, [
        section(t1, ctx.runsets["table1"], t1.reproduce_at, t1.seeds[t1.reproduce_at]),
        *beside_sections(ctx.plan, t1, ctx.runsets, ctx.results)])  # fmt: skip
    context = {
        "claims": claims, "study": verdicts.to_json(found) if found else None,
        "holding": {k: v for k, v in held.items() if k != "groups"} if held else None,
        "peers": verdicts.to_json(verdicts.peer_checks(ctx)),
        "table1": to_markdown(table1, title=False), "provenance": provenance(ctx),
        "history": history(claims), "remade": remade(claims), "precision": evidence,
        "scale": cl.SCALE, "figure_names": [p.stem for p in paths],
        "paired_error": {n: false_positive_rate("paired", n) for n in (MIN_SEEDS, 10)},
        "rules": {"tolerance": cl.CONSTRAINT_TOLERANCE, "min_share": cl.MIN_SHARE,
                  "lambda_lr": cl.LAMBDA_LR, "min_weight": cl.MIN_WEIGHT, "margin": MARGIN_SHARE,
                  "early": cl.EARLY, "identical": IDENTICAL_SHARE, "min_seeds": MIN_SEEDS},
        "claim_specs": {c.number: c for c in cl.CLAIMS},
    }  # fmt: skip
    context["captions"] = render.captions(**context)
    write_text(figure_dir / "captions.rst", render.render("captions.rst.j2", **context))
    write_text(out, render.render("report.md.j2", **context))
    write_text(figure_dir / "claims.json", json.dumps(claims, indent=1, allow_nan=False) + "\n")
    paths += [out, figure_dir / "claims.json", figure_dir / "captions.rst"]
    if found is not None:
        paths.append(figure_dir / "robustness.json")
        write_text(paths[-1], json.dumps(context["study"], indent=1, allow_nan=False) + "\n")
    return paths
