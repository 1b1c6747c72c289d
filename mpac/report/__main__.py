"""Make one artefact from finished runs: ``python -m mpac.report <artefact> --scale small --out P``.

``<artefact>`` is a sweep name: a table writes ``P.md``, ``.tex``, ``.csv`` and ``.html``; a figure
``P.pdf`` and ``P.png``; ``robustness`` ``P.md``, ``.json`` and ``.png``; ``ale_aggregate`` Table
1's runs aggregated as rliable does; ``reproduction`` the whole report. Without ``--scale`` an
artefact is made at its sweep's ``reproduce_at``. Runs missing or made at another scale or budget
are left out and listed, never averaged in; ``--require-all`` makes that an error.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from mpac.plan.sweeps import REPRODUCTION, SCALES, SweepError, load_sweeps, parse_seeds
from mpac.report import aggregate
from mpac.report.figures import save_png, study_figure, sweep_figure, write_figure
from mpac.report.runs import budget_text, left_out_notes, load_groups
from mpac.report.table import beside_sections, build_table1, load_published, section, write_table1
from mpac.runio import write_text


def make_study(out: Path, results: str | Path, sweeps: str | Path, scale: str,
               seeds: tuple[int, ...] | None) -> list[Path]:  # fmt: skip
    """The robustness study's section (``.md``), numbers (``.json``) and grid (``.png``)."""
    from mpac.report import render
    from mpac.report.study import study
    from mpac.report.verdicts import load_context, to_json

    found = study(load_context(results, sweeps, None, scale), seeds=seeds)
    if found is None:
        raise SweepError(f"no robustness sweep in {sweeps}")
    data = to_json(found)
    md = render.render("study.md.j2", study=data)
    write_text(out.with_suffix(".md"), md)
    write_text(out.with_suffix(".json"), json.dumps(data, indent=1, allow_nan=False) + "\n")
    rows = [{"claim": row["claim"], "reading": cell["reading"], "verdict": cell["verdict"],
             "changes": cell["changes"], "robust": row["robust"]}
            for row in data["rows"] for cell in row["cells"]]  # fmt: skip
    write_text(out.with_suffix(".csv"), pd.DataFrame(rows).to_csv(index=False))
    return [out.with_suffix(".md"), out.with_suffix(".json"), out.with_suffix(".csv"),
            save_png(study_figure(found), out.with_suffix(".png"))]  # fmt: skip


def make_artefact(artefact: str, scale: str, out: str | Path, results: str | Path = "results",
                  sweeps: str | Path = "sweeps", seeds: tuple[int, ...] | None = None,
                  published: str | Path = "paper/published_table1.csv", require_all: bool = False,
                  random_human: str | Path = aggregate.RANDOM_HUMAN, beside: bool | None = None,
                  ) -> tuple[list[Path], list[str]]:  # fmt: skip
    """Write one artefact; returns the paths written and the notes on runs left out. A table
    made at its own scale (or with ``beside``) adds the rows of its sweep's ``beside`` tables."""
    plan = load_sweeps(sweeps, user=True)  # a user sweep (sweeps/user/) is made here too
    name = aggregate.SWEEP if artefact == aggregate.ARTEFACT else artefact
    if name not in plan.sweeps:
        raise SweepError(f"unknown artefact {artefact!r}; known: {', '.join(plan.sweeps)}")
    sweep, out = plan.sweeps[name], Path(out)
    at = plan.scale_of(name, scale)
    seeds = sweep.seeds[at] if seeds is None else seeds
    if sweep.kind == "robustness":  # the claims under each reading, beside the baselines' runs
        return make_study(out, results, sweeps, scale, seeds), []
    runsets = load_groups(plan, [name], results, at, seeds)[name]
    notes = left_out_notes(list(runsets.values()))
    if require_all and notes:
        raise SweepError(f"{artefact}: runs left out: " + "; ".join(notes))
    if artefact == aggregate.ARTEFACT:  # not a sweep of its own: Table 1's runs, aggregated
        table = aggregate.load_random_human(random_human)
        agg = aggregate.normalised_matrix(runsets, list(sweep.envs), table)
        budget = budget_text(sweep, at, runsets.values())
        return aggregate.ale_aggregate_figures(agg, at, budget, out), agg.notes
    if sweep.kind == "table":
        # the rows of the tables beside it, where it is made at its own scale
        more = (scale == REPRODUCTION) if beside is None else beside
        sections = beside_sections(plan, sweep, None, results) if more else []
        table = build_table1(load_published(published), [section(sweep, runsets, at, seeds),
                                                          *sections])  # fmt: skip
        return write_table1(table, out), notes
    return write_figure(sweep_figure(sweep, runsets, at, seeds), out), notes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser("python -m mpac.report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("artefact")
    parser.add_argument("--scale", default=REPRODUCTION, choices=(REPRODUCTION, *SCALES))
    parser.add_argument("--out", required=True, help="output path without suffix")
    parser.add_argument("--results", default="results")
    parser.add_argument("--sweeps", default="sweeps")
    parser.add_argument("--seeds", default=None, help="e.g. 0-9 or 0,2,4 (default: the sweep's)")
    parser.add_argument("--published", default="paper/published_table1.csv")
    parser.add_argument("--require-all", action="store_true")
    parser.add_argument("--beside", action="store_true",
                        help="a table: also the rows of its sweep's beside tables, each at its "
                        "own reproduce_at (the default without --scale)")
    args = parser.parse_args(argv)
    try:
        if args.artefact == "reproduction":
            from mpac.report.report import make_report

            paths, notes = make_report(args.out, args.results, args.sweeps, args.published), []
        else:
            seeds = None if args.seeds is None else parse_seeds(args.seeds)
            paths, notes = make_artefact(args.artefact, args.scale, args.out, args.results,
                                         args.sweeps, seeds, args.published, args.require_all,
                                         beside=args.beside or None)  # fmt: skip
    except SweepError as exc:
        print(f"mpac.report: error: {exc}", file=sys.stderr)
        return 2
    for note in notes:
        print(f"mpac.report: warning: left out: {note}", file=sys.stderr)
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
