"""Table 1: final ALE scores, ours (mean over seeds, 95% bootstrap CI, n) beside the published ones
(the M-PAC paper's Table 1 and the PPO paper's A2C), laid out by ``templates/table1.*.j2``. Bold
among ours marks the better of M-PAC and A2C only where the claims' primary test detects it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from mpac.plan.sweeps import Plan, Sweep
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


def section(sweep: Sweep, runsets: dict[tuple[str, str], RunSet], scale: str,
            seeds: tuple[int, ...]) -> Section:  # fmt: skip
    return Section(runsets, list(sweep.envs), scale, budget_text(sweep, scale, runsets.values()),
                   tuple(seeds))  # fmt: skip


@dataclass
class Table1:
    """The rows and everything a caption must say."""

    rows: pd.DataFrame  # one row per game and budget: our estimates and the published values
    cells: list[dict[str, Any]]  # the same rows as the templates table1.*.j2 lay them out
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


def build_table1(published: pd.DataFrame, sections: list[Section]) -> Table1:
    """A row per env of each section (the first at the table's own scale, then the sections
    beside it, each row labelled with its scale), from its runs and the published table. Bold
    among ours marks the better of M-PAC and A2C only where the primary test detects it; among
    the paper's columns, the best of a row, as the paper does."""
    ours = (*OURS, *(p for p in PEERS if any(p[0] == v for s in sections for _, v in s.runsets)))
    rows, cells, notes = [], [], []
    for index, section in enumerate(sections):
        for env in section.envs:
            mpac, a2c = section.runsets[(env, "mpac")], section.runsets[(env, "a2c")]
            # compared by the claim tables' primary test
            relation = compared(mpac, a2c, final_score).relation if mpac.n and a2c.n else ""
            better = {BETTER: "mpac", WORSE: "a2c"}.get(relation)
            row: dict[str, object] = {"game": published.loc[env, "game"], "env": env,
                                      "scale": section.scale, "section": index}  # fmt: skip
            cell: dict[str, Any] = {"game": row["game"], "scale": section.scale,
                                    "first": index == 0, "ours": [], "published": []}
            for variant_id, _ in ours:
                runset, p = section.runsets.get((env, variant_id)), f"ours_{variant_id}_"
                est = bootstrap_ci(runset.final_scores() if runset else [])
                left_out = seeds_text(runset.left_out) if runset and runset.left_out else ""
                row |= {p + "mean": est.mean, p + "ci_low": est.low, p + "ci_high": est.high,
                        p + "n": est.n, p + "left_out": left_out,
                        p + "run": runset is not None}  # fmt: skip
                cell["ours"].append(dataclasses.asdict(est) | {
                    "bold": variant_id == better, "run": runset is not None,
                    "has_interval": est.has_interval})  # fmt: skip
            row["ours_relation"] = relation
            values = {c: float(published.loc[env, c]) for c, _, _ in PUBLISHED}
            best = max((values[c] for c, _, src in PUBLISHED if src == 1
                        and not math.isnan(values[c])), default=math.nan)  # fmt: skip
            for column, _, src in PUBLISHED:
                row[column], row[f"{column}_text"] = values[column], published.loc[env, column]
                cell["published"].append({"text": published.loc[env, column],
                                          "bold": src == 1 and values[column] == best})
            rows.append(row)
            cells.append(cell)
        notes += left_out_notes([rs for (e, _), rs in section.runsets.items() if e in section.envs])
    rates = {rule: {n: false_positive_rate(rule, n) for n in ERROR_RATE_N} for rule in RULES}
    main = sections[0]
    return Table1(pd.DataFrame(rows), cells, main.scale, main.budget, main.seeds, notes,
                  beside=sections[1:], ours=ours, error_rates=rates)  # fmt: skip


def beside_sections(plan: Plan, sweep: Sweep, runsets_of: dict[str, dict] | None,
                    results: str | Path) -> list[Section]:  # fmt: skip
    """The sections of ``sweep.beside``, each at its own reproduce_at and seeds; from
    ``runsets_of`` (loaded groups by artefact) where given, else from ``results``."""
    out = []
    for name in sweep.beside:
        other = plan.sweeps[name]
        at = other.reproduce_at
        groups = (runsets_of or {}).get(name) or load_groups(plan, [name], results, at)[name]
        out.append(section(other, groups, at, other.seeds[at]))
    return out


def _layout(table: Table1) -> dict[str, Any]:
    """What the templates ``table1.*.j2`` lay out."""
    differ = table.rows.loc[table.rows.mpac_paper_a2c != table.rows.ppo_paper_a2c, "game"]
    return {"table": table, "rows": table.cells, "published": PUBLISHED, "differ": list(differ)}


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
