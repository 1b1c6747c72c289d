"""Does bf16 autocast change learning? fp32 and bf16 learning curves side by side over seeds.

    python -m bench.precision [--env ms_pacman,seaquest] [--algo a2c] [--seeds 10] [--epochs 6]
        [--steps-per-epoch 400] [--eval-episodes 3] [--jobs 2] [--name precision_ale]
        [--runs-dir /tmp/mpac-precision] [--finished-only]

Trains ``--seeds`` seeds of each precision per env with ``python -m mpac.train`` (``threads=1``,
``--jobs`` at a time; a finished run is reused), then scores each run twice: ``area``, the mean of
the evaluations after step 0, and ``final``, the last evaluation. Per env and score: the
difference bf16 - fp32 paired by seed with its 95% bootstrap interval, and P(bf16 > fp32) with
its stratified bootstrap interval (:mod:`mpac.report.stats`). ``no_difference`` holds where the
difference's interval covers 0 and P(bf16 > fp32)'s covers 0.5. ``--finished-only`` trains
nothing and compares the seeds whose two runs are done. Writes
``results/bench/<name>.{csv,md}`` and ``<name>_curves.csv`` (every evaluation of every run).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd

from mpac.report.stats import bootstrap_ci, poi_ci

ROOT = Path(__file__).resolve().parent.parent
PRECISIONS = ("fp32", "bf16")


def train(run_dir: Path, overrides: list[str]) -> pd.DataFrame:
    """One training run through the CLI; its metrics.csv (reused if the run already finished)."""
    metrics = run_dir / "metrics.csv"
    if not (run_dir / "summary.json").exists():
        command = [sys.executable, "-m", "mpac.train", *overrides, f"run_dir={run_dir}",
                   "progress=none", "threads=1", "device=cpu"]  # fmt: skip
        subprocess.run(command, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    return pd.read_csv(metrics)


def scores(curve: pd.DataFrame) -> dict[str, float]:
    returns = curve.sort_values("epoch").eval_return_mean.to_numpy()
    return {"area": float(returns[1:].mean()), "final": float(returns[-1])}


def compare(runs: pd.DataFrame) -> list[dict]:
    """Per env and score: bf16 - fp32 paired by seed, and P(bf16 > fp32), with intervals."""
    out = []
    for env, group in runs.groupby("env", sort=False):
        for score in ("area", "final"):
            table = group.pivot(index="seed", columns="precision", values=score).dropna()
            a, b = table["fp32"].to_numpy(), table["bf16"].to_numpy()
            diff = bootstrap_ci(b - a)
            poi = poi_ci(b, a)
            out.append({
                "env": env, "score": score, "seeds": len(table),
                "fp32_mean": a.mean(), "fp32_std": a.std(ddof=1), "bf16_mean": b.mean(),
                "bf16_std": b.std(ddof=1), "diff": diff.mean, "diff_low": diff.low,
                "diff_high": diff.high, "p_bf16_better": poi.mean, "p_low": poi.low,
                "p_high": poi.high,
                "no_difference": bool(diff.low <= 0 <= diff.high and poi.low <= 0.5 <= poi.high),
            })  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> pd.DataFrame:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="ms_pacman,seaquest", help="comma-separated")
    parser.add_argument("--algo", default="a2c")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--epochs", type=int, default=6)
    parser.add_argument("--steps-per-epoch", type=int, default=400)
    parser.add_argument("--eval-episodes", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--name", default="precision_ale", help="output file stem")
    parser.add_argument("--finished-only", action="store_true")
    parser.add_argument("--runs-dir", type=Path, default=Path("/tmp/mpac-precision"))
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    args = parser.parse_args(argv)
    envs = args.env.split(",")
    budget = [f"algo={args.algo}", f"budget.epochs={args.epochs}",
              f"budget.steps_per_epoch={args.steps_per_epoch}",
              f"budget.eval_episodes={args.eval_episodes}"]  # fmt: skip
    jobs = [(e, p, s) for e in envs for s in range(args.seeds) for p in PRECISIONS]
    start = time.perf_counter()

    def run_dir(job: tuple[str, str, int]) -> Path:
        env, precision, seed = job
        return args.runs_dir / f"{env}-{args.algo}-{precision}-seed{seed}"

    if args.finished_only:
        done = {j for j in jobs if (run_dir(j) / "summary.json").exists()}
        jobs = [j for j in jobs if all((j[0], p, j[2]) in done for p in PRECISIONS)]

    def run(job: tuple[str, str, int]) -> pd.DataFrame:
        env, precision, seed = job
        overrides = [f"env={env}", *budget, f"seed={seed}", f"precision={precision}"]
        return train(run_dir(job), overrides).assign(env=env, precision=precision, seed=seed)

    with ThreadPoolExecutor(args.jobs) as pool:
        curves = pd.concat(list(pool.map(run, jobs)), ignore_index=True)
    runs = pd.DataFrame([
        {"env": e, "precision": p, "seed": s, **scores(c), "sps": float(c.sps.iloc[1:].median())}
        for (e, p, s), c in curves.groupby(["env", "precision", "seed"], sort=False)
    ])  # fmt: skip
    summary = pd.DataFrame(compare(runs))
    args.out.mkdir(parents=True, exist_ok=True)
    keep = ["env", "precision", "seed", "epoch", "env_steps", "eval_return_mean", "sps"]
    curves[keep].to_csv(args.out / f"{args.name}_curves.csv", index=False)
    summary.to_csv(args.out / f"{args.name}.csv", index=False)
    sps = runs.groupby(["env", "precision"]).sps.median().unstack()
    mean_curve = curves.groupby(["env", "precision", "epoch"]).eval_return_mean.mean().unstack()
    verdict = bool(summary.no_difference.all())
    text = "\n".join([
        f"# fp32 vs bf16 autocast: {', '.join(envs)}; {args.algo}; seeds 0-{args.seeds - 1}; "
        f"{args.epochs} x {args.steps_per_epoch} steps x envs",
        "", f"Command: `python -m bench.precision {' '.join(argv)}`", "",
        "Scores: area = mean of the evaluations after step 0, final = the last evaluation. "
        "diff = bf16 - fp32 paired by seed (95% bootstrap interval); P(bf16 > fp32) with its "
        "stratified bootstrap interval. No difference: 0 in the first and 0.5 in the second.", "",
        summary.to_markdown(index=False, floatfmt=".3f"), "",
        f"Verdict: {'no detectable difference' if verdict else 'a difference, or too few runs'}"
        f" ({len(runs)} of {len(PRECISIONS) * len(envs) * args.seeds} runs).", "",
        f"Median training steps/s (threads=1, {args.jobs} jobs at once, shared machine; this "
        f"invocation {time.perf_counter() - start:.0f} s, finished runs reused):", "",
        sps.to_markdown(floatfmt=".0f"), "",
        "Mean evaluation return over seeds, by epoch:", "",
        mean_curve.to_markdown(floatfmt=".0f"), "",
        "Per run:", "", runs.to_markdown(index=False, floatfmt=".1f"), "",
    ])  # fmt: skip
    (args.out / f"{args.name}.md").write_text(text)
    print(text)
    return summary


if __name__ == "__main__":
    main()
