"""Make one artefact from finished runs: ``python -m mpac.report <artefact> --scale small --out P``.

``<artefact>`` is a sweep name (``table1``, ``fig1a``, ``fig1b``, ``fig1b_acrobot``, ``fig2``,
``fig3``, ``fig4``, ``peer_pendulum``, ``peer_atari``, ``robustness``). A table writes ``P.md``,
``P.tex``, ``P.csv`` and ``P.html``; a figure writes ``P.pdf`` and ``P.png``; ``robustness`` (the
claims under each reading of :mod:`mpac.report.readings`) writes ``P.md``, ``P.csv`` and
``P.json``, reading every other sweep at the same ``--scale``. Without ``--scale`` an
artefact is made at its sweep's ``reproduce_at``. ``reproduction`` writes the whole report
(``--out paper/REPRODUCTION.md``, the figures beside it in ``reproduction/``), every sweep at its
``reproduce_at`` (with ``--before``, the verdicts before the rerun beside them; the precision
evidence from ``<results>/bench/``). ``ale_aggregate`` draws Table 1's runs aggregated over
its games as rliable does (:mod:`mpac.report.aggregate`). ``before --commit C --results R``
judges the runs of an older results tree (commit C's, extracted to R) by today's rules and saves
them to ``--out paper/claims_before_rerun.json``, the report's verdicts before the rerun.
Runs that are missing or made at another scale or budget are left out and listed (on stderr and
in the artefact), never averaged in. ``--require-all`` makes that an error instead.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mpac.plan.sweeps import (
    REPRODUCTION,
    SCALES,
    Plan,
    SweepError,
    describe_budget,
    load_sweeps,
    parse_seeds,
)
from mpac.report.aggregate import (
    ARTEFACT,
    RANDOM_HUMAN,
    SWEEP,
    ale_aggregate_figures,
    load_random_human,
    normalised_matrix,
)
from mpac.report.figures import curves_figure, lambdas_figure, write_figure
from mpac.report.moved import BEFORE
from mpac.report.reproduction import make_report, write_before
from mpac.report.robustness import make_study
from mpac.report.runs import RunSet, collect, expected_of, left_out_notes
from mpac.report.table import build_table1, load_published, write_table1


def gather(
    plan: Plan, artefact: str, results: str | Path, scale: str, seeds: tuple[int, ...]
) -> dict[tuple[str, str], RunSet]:
    sweep = plan.sweeps[artefact]
    return {
        (env, v.id): collect(results, scale, env, v, seeds, sweep.budgets[scale],
                             expected_of(plan, results, scale, env, v))  # fmt: skip
        for env in sweep.envs
        for v in sweep.variants
    }


def make_artefact(
    artefact: str,
    scale: str,
    out: str | Path,
    results: str | Path = "results",
    sweeps: str | Path = "sweeps",
    seeds: tuple[int, ...] | None = None,
    published: str | Path = "paper/published_table1.csv",
    require_all: bool = False,
    random_human: str | Path = RANDOM_HUMAN,
) -> tuple[list[Path], list[str]]:
    """Write one artefact; returns the paths written and the notes on runs left out."""
    plan = load_sweeps(sweeps, user=True)  # a user sweep (sweeps/user/) is made here too
    sweep_name = SWEEP if artefact == ARTEFACT else artefact
    if sweep_name not in plan.sweeps:
        raise SweepError(f"unknown artefact {artefact!r}; known: {', '.join(plan.sweeps)}")
    sweep = plan.sweeps[sweep_name]
    requested_scale = scale
    scale = plan.scale_of(sweep_name, scale)
    seeds = sweep.seeds[scale] if seeds is None else seeds
    runsets = gather(plan, sweep_name, results, scale, seeds)
    notes = left_out_notes(list(runsets.values()))
    if require_all and notes:
        raise SweepError(f"{artefact}: runs left out: " + "; ".join(notes))
    num_envs = next((rs.num_envs() for rs in runsets.values() if rs.num_envs()), None)
    budget = describe_budget(sweep.budgets[scale], num_envs)
    if sweep.kind == "robustness":  # the claims under each reading, beside the baselines' runs
        paths = make_study(out, results, sweeps, requested_scale, seeds)
        return paths, notes
    if artefact == ARTEFACT:  # not a sweep of its own: Table 1's runs, aggregated
        agg = normalised_matrix(runsets, list(sweep.envs), load_random_human(random_human))
        return ale_aggregate_figures(agg, scale, budget, out), agg.notes
    if sweep.kind == "table":
        table = build_table1(
            runsets, load_published(published), list(sweep.envs), scale, budget, seeds
        )
        return write_table1(table, out), notes
    draw = lambdas_figure if sweep.kind == "lambdas" else curves_figure
    return write_figure(draw(sweep, runsets, scale, budget, seeds), out), notes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mpac.report",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("artefact")
    parser.add_argument("--scale", default=REPRODUCTION, choices=(REPRODUCTION, *SCALES))
    parser.add_argument("--out", required=True, help="output path without suffix")
    parser.add_argument("--results", default="results")
    parser.add_argument("--sweeps", default="sweeps")
    parser.add_argument("--seeds", default=None, help="e.g. 0-9 or 0,2,4 (default: the sweep's)")
    parser.add_argument("--published", default="paper/published_table1.csv")
    parser.add_argument("--require-all", action="store_true")
    parser.add_argument(
        "--before",
        default=str(BEFORE),
        help="reproduction: the verdicts before the rerun, set beside the new ones (issue 15)",
    )
    parser.add_argument(
        "--commit",
        default=None,
        help="before: the commit whose results tree --results holds (its runs are judged by "
        "today's rules and saved to --out as the report's verdicts before the rerun)",
    )
    args = parser.parse_args(argv)
    try:
        if args.artefact == "before":
            if not args.commit:
                raise SweepError("before needs --commit, the commit the results tree is from")
            print(write_before(args.results, args.commit, args.out, args.sweeps, args.published))
            return 0
        if args.artefact == "reproduction":
            made = make_report(args.out, args.results, args.sweeps, args.published, args.before)
            for path in made:
                print(path)
            return 0
        seeds = None if args.seeds is None else parse_seeds(args.seeds)
        paths, notes = make_artefact(
            args.artefact,
            args.scale,
            args.out,
            args.results,
            args.sweeps,
            seeds,
            args.published,
            args.require_all,
        )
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
