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
from mpac.report.runs import RunSet, left_out_notes, seeds_text
from mpac.report.scores import BETTER, WORSE, compare, final_score, paired, pairs_enough
from mpac.report.stats import Estimate, bootstrap_ci, false_positive_rate

ERROR_RATE_N = (5, 10)  # seeds per group at which the false-positive rate is shown

OURS = (("a2c", "A2C"), ("mpac", "M-PAC"))
PEERS = (("sb3-ppo", "PPO"),)  # ours too, where a table's sweep runs them (else "not run")
PUBLISHED = (
    ("mpac_paper_a2c", "A2C", 1),
    ("mpac_paper_ppo", "PPO", 1),
    ("mpac_paper_mpac", "M-PAC", 1),
    ("ppo_paper_a2c", "A2C", 2),
)
SOURCE_NOTES = {
    1: "Durugkar et al. 2018 (M-PAC paper), Table 1; 10M agent steps, 10 seeds",
    2: "Schulman et al. 2017 (PPO paper), Table 6; mean of the last 100 training episodes, "
    "40M frames",
}


@dataclass
class Table1:
    """The rows and everything a caption must say."""

    rows: pd.DataFrame  # one row per game and budget: our estimates and the published values
    scale: str
    budget: str
    seeds: tuple[int, ...]
    notes: list[str]
    beside: list[Section] = field(default_factory=list)  # rows at other budgets, after these
    peers: tuple[tuple[str, str], ...] = ()  # the PEERS some row has runs of
    # rule -> n -> share of null simulations (two groups of one distribution) called different
    error_rates: dict[str, dict[int, float]] = field(default_factory=dict)

    def caption(self) -> str:
        text = (f"Final evaluation score (mean over seeds, 95% bootstrap CI, n seeds) at scale "
                f"'{self.scale}': {self.budget}; seeds {seeds_text(self.seeds)}.")  # fmt: skip
        for b in self.beside:
            text += (f" Below, {', '.join(b.envs)} at scale '{b.scale}': {b.budget}; seeds "
                     f"{seeds_text(b.seeds)}.")  # fmt: skip
        return text


@dataclass
class Section:
    """Rows of one scale: its sweep's runs, games, budget and seeds."""

    runsets: dict[tuple[str, str], RunSet]
    envs: list[str]
    scale: str
    budget: str
    seeds: tuple[int, ...]


def load_published(path: str | Path) -> pd.DataFrame:
    """The published table as text, so that a value prints exactly as its source wrote it."""
    return pd.read_csv(path, dtype=str).set_index("env")


def build_table1(runsets: dict[tuple[str, str], RunSet], published: pd.DataFrame, envs: list[str],
                 scale: str, budget: str, seeds: tuple[int, ...],
                 beside: list[Section] = ()) -> Table1:  # fmt: skip
    """Rows for ``envs`` from ``runsets[(env, variant_id)]`` and the published table, then the
    rows of each ``beside`` section (another scale's), each row labelled with its scale."""
    sections = [Section(runsets, envs, scale, budget, tuple(seeds)), *beside]
    peers = tuple(p for p in PEERS if any(p[0] == v for s in sections for _, v in s.runsets))
    rows, notes = [], []
    for index, section in enumerate(sections):
        for env in section.envs:
            row: dict[str, object] = {"game": published.loc[env, "game"], "env": env,
                                      "scale": section.scale, "section": index}  # fmt: skip
            for variant_id, _ in (*OURS, *peers):
                runset, p = section.runsets.get((env, variant_id)), f"ours_{variant_id}_"
                est = bootstrap_ci(runset.final_scores() if runset else [])
                left_out = seeds_text(runset.left_out) if runset and runset.left_out else ""
                row |= {p + "mean": est.mean, p + "ci_low": est.low, p + "ci_high": est.high,
                        p + "n": est.n, p + "left_out": left_out,
                        p + "run": runset is not None}  # fmt: skip
            row["ours_relation"] = ours_relation(section.runsets[(env, "mpac")],
                                                 section.runsets[(env, "a2c")])  # fmt: skip
            for column, _, _ in PUBLISHED:
                row[column] = float(published.loc[env, column])
                row[f"{column}_text"] = published.loc[env, column]
            rows.append(row)
        notes += left_out_notes([rs for (e, _), rs in section.runsets.items() if e in section.envs])
    rates = {rule: {n: false_positive_rate(rule, n) for n in ERROR_RATE_N} for rule in RULES}
    return Table1(pd.DataFrame(rows), scale, budget, tuple(seeds), notes, beside=list(beside),
                  peers=peers, error_rates=rates)  # fmt: skip


def beside_sections(plan: Any, sweep: Any, runsets_of: dict[str, dict] | None,
                    results: str | Path) -> list[Section]:  # fmt: skip
    """The sections of ``sweep.beside``, each at its own reproduce_at and seeds; from
    ``runsets_of`` (loaded groups by artefact) where given, else from ``results``."""
    from mpac.plan.sweeps import describe_budget
    from mpac.report.runs import load_groups

    out = []
    for name in sweep.beside:
        other = plan.sweeps[name]
        at, seeds = other.reproduce_at, other.seeds[other.reproduce_at]
        groups = (runsets_of or {}).get(name) or load_groups(plan, [name], results, at)[name]
        num_envs = next((g.num_envs() for g in groups.values() if g.num_envs()), None)
        out.append(Section(groups, list(other.envs), at,
                           describe_budget(other.budgets[at], num_envs), seeds))  # fmt: skip
    return out


# the detection rules whose false-positive rate the table states (mpac.report.stats)
RULES = {
    "paired": "the interval of the median paired difference excludes 0",
    "poi": "the interval of P(X > Y) excludes 0.5 (unpaired)",
}


def ours_relation(mpac: RunSet, a2c: RunSet) -> str:
    """Our M-PAC against our A2C on the final evaluation, by the claim tables' primary test."""
    if not mpac.n or not a2c.n:
        return ""
    c = compare(mpac, a2c, final_score)
    if pairs_enough(mpac, a2c):
        return paired(mpac, a2c, final_score, c).relation
    return c.relation


def _best(values: list[float]) -> set[int]:
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return set()
    top = max(finite)
    return {i for i, v in enumerate(values) if v == top}


def _estimate(row: pd.Series, variant_id: str) -> Estimate:
    p = f"ours_{variant_id}_"
    return Estimate(row[p + "mean"], row[p + "ci_low"], row[p + "ci_high"], int(row[p + "n"]))


def _fmt(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.1f}"


def _bold(text: str, latex: bool) -> str:
    return f"\\textbf{{{text}}}" if latex else f"**{text}**"


def _ours_text(est: Estimate, latex: bool, bold: bool, run: bool = True) -> str:
    """``mean [low, high] (n=..)``; only the mean is bold."""
    if not run:
        return "--" if latex else "not run"
    if est.n == 0:
        return "--" if latex else "no runs"
    mean = _bold(_fmt(est.mean), latex) if bold else _fmt(est.mean)
    ci = f"[{_fmt(est.low)}, {_fmt(est.high)}]" if est.has_interval else "[no CI]"
    if latex:
        return f"{mean} {{\\scriptsize {ci} ({est.n})}}"
    return f"{mean} {ci} (n={est.n})"


def _cells(row: pd.Series, latex: bool, peers: tuple[tuple[str, str], ...],
           published: bool = True) -> list[str]:  # fmt: skip
    ours = [_estimate(row, v) for v, _ in OURS]
    # bold only a detectable difference: M-PAC better or worse than A2C (OURS is A2C, M-PAC)
    ours_best = {BETTER: {1}, WORSE: {0}}.get(row.get("ours_relation", ""), set())
    cells = [_ours_text(est, latex, i in ours_best) for i, est in enumerate(ours)]
    cells += [_ours_text(_estimate(row, v), latex, False, bool(row[f"ours_{v}_run"]))
              for v, _ in peers]  # fmt: skip
    if not published:  # a row of a table beside: the published values are the row above's
        return cells + ["" for _ in PUBLISHED]
    paper_cols = [c for c, _, src in PUBLISHED if src == 1]
    paper_best = {paper_cols[i] for i in _best([row[c] for c in paper_cols])}
    for column, _, _ in PUBLISHED:
        text = row[f"{column}_text"]
        cells.append(_bold(text, latex) if column in paper_best else text)
    return cells


def _layout(table: Table1, latex: bool) -> dict[str, Any]:
    """What the templates ``table1.*.j2`` lay out: the head, the rows' cells, the sources."""
    ours, scales = (*OURS, *table.peers), ["Scale"] if table.beside else []  # rows of 2 scales
    labels = [*scales, *[label for _, label in ours], *[label for _, label, _ in PUBLISHED]]
    head = ["Game", *scales, *[f"{label} (ours)" for _, label in ours],
            *[f"{label} [{src}]" for _, label, src in PUBLISHED]]  # fmt: skip
    rows = [[row["game"], *([row["scale"]] if scales else []),
             *_cells(row, latex, table.peers, row["section"] == 0)]
            for _, row in table.rows.iterrows()]  # fmt: skip
    return {"table": table, "head": head, "labels": labels, "rows": rows, "rules": RULES,
            "sources": SOURCE_NOTES, "differ": a2c_sources_differ(table)}  # fmt: skip


def to_markdown(table: Table1, title: bool = True) -> str:
    """Table 1 as markdown; ``title=False`` leaves out the heading, for embedding in a report."""
    return render("table1.md.j2", title=title, **_layout(table, latex=False))


def to_html(table: Table1) -> str:
    """Table 1 as one HTML page, the Markdown's content: what Snakemake's HTML report shows."""
    lines = to_markdown(table, title=False).splitlines()
    notes = [line.lstrip("- ") for line in lines[1:] if line and not line.startswith("|")]
    return render("table1.html.j2", caption=lines[0], notes=notes, **_layout(table, latex=False))


def to_latex(table: Table1) -> str:
    """A booktabs table like the paper's, with the scale and budget in the caption."""
    return render("table1.tex.j2", **_layout(table, latex=True))


def a2c_sources_differ(table: Table1) -> list[str]:
    """Games where the M-PAC paper's A2C is not the PPO paper's: shown, not hidden."""
    rows = table.rows
    return list(rows.loc[rows.mpac_paper_a2c != rows.ppo_paper_a2c, "game"])


def to_csv(table: Table1) -> str:
    frame = table.rows.drop(columns=[c for c in table.rows.columns if c.endswith("_text")])
    sections = [(table.budget, table.seeds), *((b.budget, b.seeds) for b in table.beside)]
    index = frame.pop("section")
    frame["budget"] = [sections[i][0] for i in index]
    frame["seeds"] = [seeds_text(sections[i][1]) for i in index]
    return frame.to_csv(index=False, float_format="%.6g")


def write_table1(table: Table1, prefix: str | Path) -> list[Path]:
    """``prefix.md``, ``.tex``, ``.csv`` and ``.html``; returns the paths written."""
    from mpac.runio import write_text

    paths = [Path(prefix).with_suffix(suffix) for suffix in (".md", ".tex", ".csv", ".html")]
    for path, make in zip(paths, (to_markdown, to_latex, to_csv, to_html), strict=True):
        write_text(path, make(table))
    return paths
