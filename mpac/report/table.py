"""Table 1: final ALE scores, ours (mean over seeds, 95% bootstrap CI, n) beside the published ones.

One row per game, in the paper's order. Columns: our A2C and M-PAC; the M-PAC paper's A2C, PPO and
M-PAC (its Table 1); the PPO paper's A2C (its Table 6), which differs from the M-PAC paper's on
MsPacman and Qbert. Bold among the M-PAC paper's three columns marks the best of a row, as in the
paper; among ours it marks the better of M-PAC and A2C only where the difference is detectable, by
the claim tables' primary test (paired by seed: the interval of the median per-seed difference
excludes 0; rliable's P(X > Y) where the seeds are not shared). The notes give the rate at which
that rule, and rliable's unpaired one, call a difference between groups that do not differ, at
n = 5 (the ALE peer check) and n = 10, by simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from mpac.report.runs import RunSet, left_out_notes, seeds_text
from mpac.report.scores import BETTER, WORSE, compare, final_score, paired, pairs_enough
from mpac.report.stats import Estimate, bootstrap_ci, false_positive_rate

ERROR_RATE_N = (5, 10)  # seeds per group at which the false-positive rate is shown

OURS = (("a2c", "A2C"), ("mpac", "M-PAC"))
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

    rows: pd.DataFrame  # one row per game: our estimates and the published values
    scale: str
    budget: str
    seeds: tuple[int, ...]
    notes: list[str]
    # rule -> n -> share of null simulations (two groups of one distribution) called different
    error_rates: dict[str, dict[int, float]] = field(default_factory=dict)

    def caption(self) -> str:
        return (
            f"Final evaluation score (mean over seeds, 95% bootstrap CI, n seeds) at scale "
            f"'{self.scale}': {self.budget}; seeds {seeds_text(self.seeds)}."
        )


def load_published(path: str | Path) -> pd.DataFrame:
    """The published table as text, so that a value prints exactly as its source wrote it."""
    return pd.read_csv(path, dtype=str).set_index("env")


def build_table1(
    runsets: dict[tuple[str, str], RunSet],
    published: pd.DataFrame,
    envs: list[str],
    scale: str,
    budget: str,
    seeds: tuple[int, ...],
) -> Table1:
    """Rows for ``envs`` from ``runsets[(env, variant_id)]`` and the published table."""
    rows = []
    for env in envs:
        row: dict[str, object] = {"game": published.loc[env, "game"], "env": env}
        for variant_id, _ in OURS:
            runset = runsets[(env, variant_id)]
            est = bootstrap_ci(runset.final_scores())
            row.update(
                {
                    f"ours_{variant_id}_mean": est.mean,
                    f"ours_{variant_id}_ci_low": est.low,
                    f"ours_{variant_id}_ci_high": est.high,
                    f"ours_{variant_id}_n": est.n,
                    f"ours_{variant_id}_left_out": seeds_text(runset.left_out)
                    if runset.left_out
                    else "",
                }
            )
        row["ours_relation"] = ours_relation(runsets[(env, "mpac")], runsets[(env, "a2c")])
        for column, _, _ in PUBLISHED:
            row[column] = float(published.loc[env, column])
            row[f"{column}_text"] = published.loc[env, column]
        rows.append(row)
    notes = left_out_notes([runsets[(e, v)] for e in envs for v, _ in OURS])
    rates = {rule: {n: false_positive_rate(rule, n) for n in ERROR_RATE_N} for rule in RULES}
    return Table1(pd.DataFrame(rows), scale, budget, tuple(seeds), notes, rates)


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


def _ours_text(est: Estimate, latex: bool, bold: bool) -> str:
    """``mean [low, high] (n=..)``; only the mean is bold."""
    if est.n == 0:
        return "--" if latex else "no runs"
    mean = _bold(_fmt(est.mean), latex) if bold else _fmt(est.mean)
    ci = f"[{_fmt(est.low)}, {_fmt(est.high)}]" if est.has_interval else "[no CI]"
    if latex:
        return f"{mean} {{\\scriptsize {ci} ({est.n})}}"
    return f"{mean} {ci} (n={est.n})"


def _cells(row: pd.Series, latex: bool) -> list[str]:
    ours = [_estimate(row, v) for v, _ in OURS]
    # bold only a detectable difference: M-PAC better or worse than A2C (OURS is A2C, M-PAC)
    ours_best = {BETTER: {1}, WORSE: {0}}.get(row.get("ours_relation", ""), set())
    cells = [_ours_text(est, latex, i in ours_best) for i, est in enumerate(ours)]
    paper_cols = [c for c, _, src in PUBLISHED if src == 1]
    paper_best = {paper_cols[i] for i in _best([row[c] for c in paper_cols])}
    for column, _, _ in PUBLISHED:
        text = row[f"{column}_text"]
        cells.append(_bold(text, latex) if column in paper_best else text)
    return cells


def to_markdown(table: Table1, title: bool = True) -> str:
    """Table 1 as markdown; ``title=False`` leaves out the heading, for embedding in a report."""
    head = [
        "Game",
        *[f"{label} (ours)" for _, label in OURS],
        *[f"{label} [{src}]" for _, label, src in PUBLISHED],
    ]
    lines = [
        *(["# Table 1: Comparison on ALE", ""] if title else []),
        table.caption(),
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join(["---"] + [":---:"] * (len(head) - 1)) + "|",
    ]
    for _, row in table.rows.iterrows():
        lines.append("| " + " | ".join([row["game"], *_cells(row, latex=False)]) + " |")
    lines += [
        "",
        "Bold: among the M-PAC paper's three columns, the best of a row (as in the paper); "
        "among ours, the better of M-PAC and A2C only where the difference is detectable "
        "(paired by seed: the 95% interval of the median per-seed difference of final scores "
        "excludes 0), so a row without bold shows no detectable difference. Ours are means "
        "[95% bootstrap CI of the mean], as the paper prints means; the claim tables show "
        "IQMs (rliable's interquartile mean) of the same runs.",
        *error_rate_notes(table),
    ]
    lines += [f"[{k}] {v}." for k, v in SOURCE_NOTES.items()]
    differ = a2c_sources_differ(table)
    if differ:
        lines.append(f"A2C [1] and A2C [2] differ on {', '.join(differ)}; they agree elsewhere.")
    if table.notes:
        lines += ["", "Runs left out (a cell shows fewer seeds, never a silent average):"]
        lines += [f"- {note}" for note in table.notes]
    return "\n".join(lines) + "\n"


def error_rate_notes(table: Table1) -> list[str]:
    """Each detection rule's false-positive rate at the seeds shown, by simulation."""
    if not table.error_rates:
        return []
    rates = "; ".join(
        f"{RULES[rule]}: " + ", ".join(f"{rate:.1%} at n = {n}" for n, rate in sorted(by_n.items()))
        for rule, by_n in table.error_rates.items()
    )
    return [
        "",
        "Error rate of the 95% rules, by simulation (pairs of groups drawn from one normal "
        f"distribution): {rates}. Nominal is 5%; at n = 5 "
        "(the ALE peer check) a bootstrap interval is too narrow, so a single difference "
        "there is weak evidence.",
    ]


def to_html(table: Table1) -> str:
    """Table 1 as one HTML page, the Markdown's content: what Snakemake's HTML report shows."""
    import html
    import re

    def text(line: str) -> str:  # the Markdown's **bold**, escaped
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(line))

    lines = to_markdown(table, title=False).splitlines()
    rows = [line.strip("|").split(" | ") for line in lines if line.startswith("| ")]
    notes = [line for line in lines[1:] if line and not line.startswith("|")]
    head = "".join(f"<th>{text(c.strip())}</th>" for c in rows[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{text(c.strip())}</td>" for c in row) + "</tr>" for row in rows[1:]
    )
    style = (
        "body{font-family:sans-serif;font-size:14px}table{border-collapse:collapse}"
        "td,th{border-bottom:1px solid #ccc;padding:4px 8px;text-align:center}"
        "td:first-child{text-align:left}"
    )
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><style>{style}</style></head><body>"
        f"<h3>Table 1: Comparison on ALE</h3><p>{text(lines[0])}</p>"
        f"<table><tr>{head}</tr>{body}</table>"
        + "".join(f"<p>{text(line.lstrip('- '))}</p>" for line in notes)
        + "</body></html>\n"
    )


def a2c_sources_differ(table: Table1) -> list[str]:
    """Games where the M-PAC paper's A2C is not the PPO paper's: shown, not hidden."""
    rows = table.rows
    return list(rows.loc[rows.mpac_paper_a2c != rows.ppo_paper_a2c, "game"])


def _latex_escape(text: str) -> str:
    return (
        text.replace("\\", "\\textbackslash{}")
        .replace("_", "\\_")
        .replace("%", "\\%")
        .replace("&", "\\&")
        .replace("#", "\\#")
    )


def to_latex(table: Table1) -> str:
    """A booktabs table like the paper's, with the scale and budget in the caption."""
    lines = [
        "% Table 1, made by python -m mpac.report table1; needs \\usepackage{booktabs}",
        "\\begin{table}",
        "\\centering",
        "\\begin{tabular}{l" + "c" * (len(OURS) + len(PUBLISHED)) + "}",
        "\\toprule",
        " & \\multicolumn{2}{c}{Ours (" + _latex_escape(table.scale) + ")} & "
        "\\multicolumn{3}{c}{Durugkar et al.\\ 2018} & Schulman et al.\\ 2017 \\\\",
        "\\cmidrule(lr){2-3} \\cmidrule(lr){4-6} \\cmidrule(lr){7-7}",
        "Game & "
        + " & ".join([label for _, label in OURS] + [label for _, label, _ in PUBLISHED])
        + " \\\\",
        "\\midrule",
    ]
    for _, row in table.rows.iterrows():
        lines.append(" & ".join([row["game"], *_cells(row, latex=True)]) + " \\\\")
    caption = _latex_escape(table.caption()) + (
        " Ours: mean {\\scriptsize [95\\% CI] (seeds)}. Bold: the best of a row among ours and "
        "among Durugkar et al.'s columns. Sources: "
        + "; ".join(f"{k}: {_latex_escape(v)}" for k, v in SOURCE_NOTES.items())
        + "."
    )
    if table.notes:
        caption += " Left out: " + _latex_escape("; ".join(table.notes)) + "."
    lines += [
        "\\bottomrule",
        "\\end{tabular}",
        f"\\caption{{{caption}}}",
        "\\label{table:results}",
        "\\end{table}",
    ]
    return "\n".join(lines) + "\n"


def to_csv(table: Table1) -> str:
    frame = table.rows.drop(columns=[c for c in table.rows.columns if c.endswith("_text")])
    frame["scale"] = table.scale
    frame["budget"] = table.budget
    frame["seeds"] = seeds_text(table.seeds)
    return frame.to_csv(index=False, float_format="%.6g")


def write_table1(table: Table1, prefix: str | Path) -> list[Path]:
    """``prefix.md``, ``.tex``, ``.csv`` and ``.html``; returns the paths written."""
    from mpac.runio import write_text

    prefix = Path(prefix)
    written = []
    for suffix, text in (
        (".md", to_markdown(table)),
        (".tex", to_latex(table)),
        (".csv", to_csv(table)),
        (".html", to_html(table)),
    ):
        path = prefix.with_suffix(suffix)
        write_text(path, text)
        written.append(path)
    return written
