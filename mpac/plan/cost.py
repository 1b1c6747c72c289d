"""How long a run takes: a small cost model measured on this project's 2-core machine.

It sizes the ``small`` scale (``snakemake --cores 2 all`` within 8 hours on 2 cores), gives each
training job a ``runtime`` resource for SLURM, and prints what a scale will cost
(``python -m mpac.plan.cost --scale small``, or one artefact's runs:
``--scale medium --artefact peer_atari``). The constants are measurements, one thread per
job, fp32, on an otherwise idle 2-core x86 VM (2026-12); see docs/WORKFLOW.md for how to remeasure.
A faster trainer only makes the estimates pessimistic. ``--measured results`` sets the wall times
the committed runs recorded (``summary.json``) beside the estimates, per run group.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from collections.abc import Sequence
from pathlib import Path

from mpac.conf import group_option
from mpac.plan.sweeps import SCALES, Plan, load_sweeps, parse_seeds

# env steps per second of one training job (all parallel envs counted), A2C, 1 thread
TRAIN_SPS = {"classic": 5700.0, "atari": 575.0}
# the time one preference adds, relative to A2C (pendulum, 100-epoch equivalents of 4-epoch runs)
PREFERENCE_COST = {"entropy": 0.10, "conserve": 0.15, "reference": 1.20, "gail": 0.80}
# seconds per evaluation episode (episodes run side by side; near-random policies), 1 thread
EVAL_EPISODE_S = {
    "pendulum": 0.03,
    "acrobot": 0.05,
    "cartpole": 0.01,
    "ms_pacman": 2.2,
    "beam_rider": 4.2,
    "breakout": 1.0,
    "pong": 1.0,
    "seaquest": 2.4,
    "space_invaders": 2.6,
    "qbert": 2.0,
}
STARTUP_S = {"classic": 4.0, "atari": 6.0}  # python, torch, hydra, envs
DEMO_STEP_S = {"classic": 1 / 2000.0, "atari": 1 / 400.0}  # recording one transition


def env_info(env: str) -> tuple[str, int]:
    """``(kind, num_envs)`` of an env, read from the package's Hydra config."""
    conf = group_option("env", env)
    return conf["kind"], int(conf["num_envs"])


def run_seconds(env: str, budget: dict[str, int], preferences: tuple[str, ...] = ()) -> float:
    """Estimated wall time of one training run on one core."""
    kind, num_envs = env_info(env)
    steps = budget["epochs"] * budget["steps_per_epoch"] * num_envs
    train = steps / TRAIN_SPS[kind] * (1.0 + sum(PREFERENCE_COST.get(p, 0.5) for p in preferences))
    evals = (budget["epochs"] + 1) * budget["eval_episodes"] * EVAL_EPISODE_S.get(env, 2.0)
    return STARTUP_S[kind] + train + evals


def runtime_minutes(seconds: float, safety: float = 2.0) -> int:
    """A wall-time request for a scheduler: twice the estimate plus 10 minutes, rounded up."""
    return int(math.ceil(seconds * safety / 60.0)) + 10


def _demo_envs(plan: Plan, artefacts: Sequence[str] | None) -> list[str]:
    """The envs whose expert and demonstrations the artefacts (all by default) need."""
    if artefacts is None:
        return plan.demo_envs()
    sweeps = [plan.sweeps[a] for a in artefacts]
    return sorted({e for s in sweeps for e in s.envs for v in s.variants if v.needs_demos})


def plan_seconds(
    plan: Plan,
    scale: str,
    seeds: tuple[int, ...] | None = None,
    artefacts: Sequence[str] | None = None,
) -> dict[str, float]:
    """Core-seconds of everything ``all`` (or the artefacts named) trains at ``scale``, by part."""
    parts = {"runs": 0.0, "experts": 0.0, "demos": 0.0}
    for cell in plan.cells(scale, seeds, artefacts):
        budget = plan.budget(cell.env, scale)
        parts["runs"] += run_seconds(cell.env, budget, cell.variant.preferences)
    for env in _demo_envs(plan, artefacts):
        source = plan.demo_sources[env]
        parts["experts"] += run_seconds(env, source.expert_budgets[scale])
        kind, _ = env_info(env)
        size = source.demo_size[scale]
        transitions = size.get("transitions") or size["episodes"] * size.get("max_steps", 2000)
        parts["demos"] += STARTUP_S[kind] + transitions * DEMO_STEP_S[kind]
    return parts


def largest_job(
    plan: Plan,
    scale: str,
    seeds: tuple[int, ...] | None = None,
    artefacts: Sequence[str] | None = None,
) -> tuple[str, float]:
    """The training job with the longest estimate: ``("env/variant", seconds)``."""
    name, longest = "", 0.0
    for cell in plan.cells(scale, seeds, artefacts):
        seconds = run_seconds(cell.env, plan.budget(cell.env, scale), cell.variant.preferences)
        if seconds > longest:
            name, longest = f"{cell.env}/{cell.variant.id}", seconds
    return name, longest


def summary_line(
    plan: Plan,
    scale: str,
    seeds: tuple[int, ...] | None = None,
    artefacts: Sequence[str] | None = None,
) -> str:
    """One line for a cluster plan: jobs, core-hours and the largest job, with units."""
    # runs; an expert and a demonstration file per env with demonstrations
    jobs = len(plan.cells(scale, seeds, artefacts)) + 2 * len(_demo_envs(plan, artefacts))
    hours = sum(plan_seconds(plan, scale, seeds, artefacts).values()) / 3600
    name, longest = largest_job(plan, scale, seeds, artefacts)
    request = runtime_minutes(longest)
    return (
        f"{scale}: {jobs} jobs, {hours:.1f} core-hours at one thread a job; largest job {name}, "
        f"about {longest / 3600:.1f} h (runtime request {request} min = {request / 60:.1f} h)"
    )


def measured_lines(
    plan: Plan,
    scale: str,
    results: str | Path,
    seeds: tuple[int, ...] | None = None,
    artefacts: Sequence[str] | None = None,
) -> list[str]:
    """The wall times the finished runs recorded, per (env, variant), beside the estimate.

    A run's ``wall_s`` is its own time as it ran (beside other jobs, at its threads). A resumed
    run's sums its stretches (mpac.run carries it in the checkpoint) but not the part of an epoch
    each stop cut off, and its stretches may have run on other machines, so those are counted
    apart, not timed."""
    groups: dict[tuple[str, str], dict] = {}
    for cell in plan.cells(scale, seeds, artefacts):
        key = (cell.env, cell.variant.id)
        if key not in groups:  # the estimate once per group, not per seed
            budget = plan.budget(cell.env, scale)
            estimate = run_seconds(cell.env, budget, cell.variant.preferences)
            groups[key] = {"wall": [], "missing": [], "resumed": [], "estimate": estimate}
        g = groups[key]
        summary = cell.run_dir(results, scale) / "summary.json"
        if not summary.is_file():
            g["missing"].append(cell.seed)
            continue
        s = json.loads(summary.read_text())
        g["resumed" if s.get("resumed") else "wall"].append(float(s["wall_s"]))
    lines = [
        "| env / variant | runs timed | median wall, min | estimate, min | measured / estimate "
        "| core-hours timed | resumed (not timed) | missing |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    timed = 0.0
    for (env, variant), g in groups.items():
        wall = g["wall"]
        median = statistics.median(wall) if wall else math.nan
        estimate = g["estimate"]
        timed += sum(wall)
        lines.append(
            f"| {env} / {variant} | {len(wall)} | {median / 60:.1f} | {estimate / 60:.1f} "
            f"| {median / estimate:.2f} | {sum(wall) / 3600:.2f} | {len(g['resumed'])} "
            f"| {len(g['missing'])} |"
        )
    lines.append(f"\ntimed runs: {timed / 3600:.2f} core-hours in all (one job a core)")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mpac.plan.cost", description=__doc__)
    parser.add_argument("--scale", default="small", choices=SCALES)
    parser.add_argument("--seeds", default=None)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--sweeps", default="sweeps")
    parser.add_argument(
        "--artefact",
        action="append",
        help="only this artefact's runs (repeatable; default: all); a run it shares with "
        "another artefact counts here too",
    )
    parser.add_argument(
        "--measured",
        metavar="RESULTS",
        help="also print the wall times the finished runs under RESULTS recorded, per run group",
    )
    args = parser.parse_args(argv)
    plan = load_sweeps(args.sweeps)
    unknown = [a for a in args.artefact or () if a not in plan.sweeps]
    if unknown:
        parser.error(f"unknown artefact {unknown[0]!r}; known: {', '.join(plan.sweeps)}")
    seeds = None if args.seeds is None else parse_seeds(args.seeds)
    parts = plan_seconds(plan, args.scale, seeds, args.artefact)
    total = sum(parts.values())
    for name, seconds in parts.items():
        print(f"{name:8s} {seconds / 3600:8.2f} core-hours")
    print(
        f"total    {total / 3600:8.2f} core-hours = {total / 3600 / args.cores:.2f} h "
        f"on {args.cores} cores (perfectly packed)"
    )
    print(summary_line(plan, args.scale, seeds, args.artefact))
    if args.measured:
        if not Path(args.measured).is_dir():
            parser.error(f"--measured: no results folder {args.measured!r}")
        print()
        print("\n".join(measured_lines(plan, args.scale, args.measured, seeds, args.artefact)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
