"""Table 1: final ALE scores, ours (mean over seeds, 95% bootstrap CI, n) beside the published ones
(the M-PAC paper's Table 1 and the PPO paper's A2C), laid out by ``templates/table1.*.j2``. Bold
among ours marks the better of M-PAC and A2C only where the claims' primary test detects it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from mpac.report.render import render
from mpac.report.runs import RunSet, budget_text, left_out_notes, load_groups, seeds_text
from mpac.report.scores import BETTER, WORSE, compared, final_score
from mpac.report.stats import bootstrap_ci, false_positive_rate
from mpac.runio import write_text

ERROR_RATE_N = (5, 10)  # seeds per group at which the false-positive rate is shown
RULES = ("paired", "poi")  # the rules whose false-positive rate it states (mpac.report.stats)
OURS = (("a2c", "A2C"), ("mpac", "M-PAC"))
PEERS = (("sb3-ppo", "PPO"),)  # ours too, where a table's sweep runs them (else "not run")
# column, label and source (the ``sources`` of templates/table1.j2)
PUBLISHED = (
    ("mpac_paper_a2c", "A2C", 1),
    ("mpac_paper_ppo", "PPO", 1),
    ("mpac_paper_mpac", "M-PAC", 1),
    ("ppo_paper_a2c", "A2C", 2),
)


@dataclass
class Section:
    """Rows of one scale: its sweep's runs, games, budget and seeds."""

    runsets: dict[tuple[str, str], RunSet]
    envs: list[str]
    scale: str
    budget: str
    seeds: tuple[int, ...]


@dataclass
class Table1:
    """The rows and everything a caption must say."""

    rows: pd.DataFrame  # one row per game and budget: our estimates and the published values
    scale: str
    budget: str
    seeds: tuple[int, ...]
    notes: list[str]
    beside: list[Section] = field(default_factory=list)  # rows at other budgets, after these
    ours: tuple[tuple[str, str], ...] = OURS  # and the PEERS some row has runs of
    # rule -> n -> share of null simulations (two groups of one distribution) called different
    error_rates: dict[str, dict[int, float]] = field(default_factory=dict)


def load_published(path: str | Path) -> pd.DataFrame:
    """The published table as text, so that a value prints exactly as its source wrote it."""
    return pd.read_csv(path, dtype=str).set_index("env")


def build_table1(runsets: dict[tuple[str, str], RunSet], published: pd.DataFrame, envs: list[str],
                 scale: str, budget: str, seeds: tuple[int, ...],
                 beside: list[Section] = ()) -> Table1:  # fmt: skip
    """Rows for ``envs`` from ``runsets[(env, variant_id)]`` and the published table, then the
    rows of each ``beside`` section (another scale's), each row labelled with its scale."""
    sections = [Section(runsets, envs, scale, budget, tuple(seeds)), *beside]
    ours = (*OURS, *(p for p in PEERS if any(p[0] == v for s in sections for _, v in s.runsets)))
    rows, notes = [], []
    for index, section in enumerate(sections):
        for env in section.envs:
            row: dict[str, object] = {"game": published.loc[env, "game"], "env": env,
                                      "scale": section.scale, "section": index}  # fmt: skip
            for variant_id, _ in ours:
                runset, p = section.runsets.get((env, variant_id)), f"ours_{variant_id}_"
                est = bootstrap_ci(runset.final_scores() if runset else [])
                left_out = seeds_text(runset.left_out) if runset and runset.left_out else ""
                row |= {p + "mean": est.mean, p + "ci_low": est.low, p + "ci_high": est.high,
                        p + "n": est.n, p + "left_out": left_out,
                        p + "run": runset is not None}  # fmt: skip
            mpac, a2c = section.runsets[(env, "mpac")], section.runsets[(env, "a2c")]
            both = mpac.n and a2c.n  # compared by the claim tables' primary test
            row["ours_relation"] = compared(mpac, a2c, final_score).relation if both else ""
            for column, _, _ in PUBLISHED:
                row[column] = float(published.loc[env, column])
                row[f"{column}_text"] = published.loc[env, column]
            rows.append(row)
        notes += left_out_notes([rs for (e, _), rs in section.runsets.items() if e in section.envs])
    rates = {rule: {n: false_positive_rate(rule, n) for n in ERROR_RATE_N} for rule in RULES}
    return Table1(pd.DataFrame(rows), scale, budget, tuple(seeds), notes, beside=list(beside),
                  ours=ours, error_rates=rates)  # fmt: skip


def beside_sections(plan: Any, sweep: Any, runsets_of: dict[str, dict] | None,
                    results: str | Path) -> list[Section]:  # fmt: skip
    """The sections of ``sweep.beside``, each at its own reproduce_at and seeds; from
    ``runsets_of`` (loaded groups by artefact) where given, else from ``results``."""
    out = []
    for name in sweep.beside:
        other = plan.sweeps[name]
        at = other.reproduce_at
        groups = (runsets_of or {}).get(name) or load_groups(plan, [name], results, at)[name]
        out.append(Section(groups, list(other.envs), at, budget_text(other, at, groups.values()),
                           other.seeds[at]))  # fmt: skip
    return out


def _ours(row: pd.Series, variant_id: str, bold: bool) -> dict[str, Any]:
    p = f"ours_{variant_id}_"
    return {"mean": row[p + "mean"], "low": row[p + "ci_low"], "high": row[p + "ci_high"],
            "n": int(row[p + "n"]), "bold": bold, "run": bool(row[p + "run"]),
            "has_interval": row[p + "n"] >= 2 and not math.isnan(row[p + "ci_low"])}  # fmt: skip


def _layout(table: Table1) -> dict[str, Any]:
    """What the templates ``table1.*.j2`` lay out: each row's estimates and published values,
    and which are bold (among ours, only a difference the primary test detects)."""
    rows = []
    for _, row in table.rows.iterrows():
        better = {BETTER: "mpac", WORSE: "a2c"}.get(row["ours_relation"])
        paper = [row[c] for c, _, src in PUBLISHED if src == 1 and not math.isnan(row[c])]
        best = max(paper, default=math.nan)  # bold as the paper: the best of its three columns
        published = [{"text": row[f"{c}_text"], "bold": src == 1 and row[c] == best}
                     for c, _, src in PUBLISHED]  # fmt: skip
        rows.append({"game": row["game"], "scale": row["scale"], "first": row["section"] == 0,
                     "ours": [_ours(row, v, v == better) for v, _ in table.ours],
                     "published": published})  # fmt: skip
    differ = table.rows.loc[table.rows.mpac_paper_a2c != table.rows.ppo_paper_a2c, "game"]
    return {"table": table, "rows": rows, "published": PUBLISHED, "differ": list(differ)}


def to_markdown(table: Table1, title: bool = True) -> str:
    """Table 1 as markdown; ``title=False`` leaves out the heading, for embedding in a report."""
    return render("table1.md.j2", title=title, **_layout(table))


def to_html(table: Table1) -> str:
    """Table 1 as one HTML page, the Markdown's content: what Snakemake's HTML report shows."""
    lines = to_markdown(table, title=False).splitlines()
    cells = [[c.strip() for c in line.split("|")[1:-1]] for line in lines if line.startswith("| ")]
    notes = [line.lstrip("- ") for line in lines[1:] if line and not line.startswith("|")]
    return render("table1.html.j2", caption=lines[0], head=cells[0], rows=cells[1:], notes=notes)


def to_latex(table: Table1) -> str:
    """A booktabs table like the paper's, with the scale and budget in the caption."""
    return render("table1.tex.j2", **_layout(table))


def to_csv(table: Table1) -> str:
    frame = table.rows.drop(columns=[c for c in table.rows.columns if c.endswith("_text")])
    sections = [(table.budget, table.seeds), *((b.budget, b.seeds) for b in table.beside)]
    index = frame.pop("section")
    frame["budget"] = [sections[i][0] for i in index]
    frame["seeds"] = [seeds_text(sections[i][1]) for i in index]
    return frame.to_csv(index=False, float_format="%.6g")


def write_table1(table: Table1, prefix: str | Path) -> list[Path]:
    """``prefix.md``, ``.tex``, ``.csv`` and ``.html``; returns the paths written."""
    paths = [Path(prefix).with_suffix(suffix) for suffix in (".md", ".tex", ".csv", ".html")]
    for path, make in zip(paths, (to_markdown, to_latex, to_csv, to_html), strict=True):
        write_text(path, make(table))
    return paths
