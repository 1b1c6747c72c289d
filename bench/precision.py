"""Does bf16 autocast change learning? fp32 and bf16 learning curves side by side over seeds.

    python -m bench.precision [--env pendulum] [--algo mpac] [--seeds 5] [--epochs 20]
        [--steps-per-epoch 1000] [--jobs 2] [--runs-dir /tmp/mpac-precision]

Trains ``--seeds`` seeds of each precision with ``python -m mpac.train`` (``threads=1``, ``--jobs``
at a time), then compares two scores per run: the final return (mean of the last three
evaluations) and the area under the curve (mean of every evaluation after the first). For each the
difference of means bf16 - fp32 is reported with a 95% bootstrap interval and an exact
two-sided permutation test (all splits of the 2n runs into two groups of n; no normality assumed,
unlike a Welch test), beside the seed-to-seed spread. Writes ``results/bench/precision.{csv,md}``
(summary) and ``precision_curves.csv`` (every evaluation of every run).
"""

from __future__ import annotations

import argparse
import itertools
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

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
    return {"final": float(returns[-3:].mean()), "auc": float(returns[1:].mean())}


def permutation_p(a: np.ndarray, b: np.ndarray) -> float:
    """Exact two-sided p of |mean(a) - mean(b)| over every relabelling of the pooled runs."""
    pooled = np.concatenate([a, b])
    observed = abs(a.mean() - b.mean())
    count = total = 0
    for chosen in itertools.combinations(range(len(pooled)), len(a)):
        mask = np.zeros(len(pooled), dtype=bool)
        mask[list(chosen)] = True
        count += abs(pooled[mask].mean() - pooled[~mask].mean()) >= observed - 1e-12
        total += 1
    return count / total


def bootstrap_ci(
    a: np.ndarray, b: np.ndarray, n: int = 20_000, seed: int = 0
) -> tuple[float, float]:
    """95% percentile interval of mean(b) - mean(a), resampling each group's runs."""
    rng = np.random.default_rng(seed)
    diffs = rng.choice(b, (n, len(b))).mean(1) - rng.choice(a, (n, len(a))).mean(1)
    low, high = np.percentile(diffs, [2.5, 97.5])
    return float(low), float(high)


def compare(table: pd.DataFrame) -> list[dict]:
    out = []
    for score in ("final", "auc"):
        a = table[table.precision == "fp32"][score].to_numpy()
        b = table[table.precision == "bf16"][score].to_numpy()
        low, high = bootstrap_ci(a, b)
        out.append({
            "score": score, "fp32_mean": a.mean(), "fp32_std": a.std(ddof=1),
            "bf16_mean": b.mean(), "bf16_std": b.std(ddof=1), "diff": b.mean() - a.mean(),
            "ci95_low": low, "ci95_high": high, "permutation_p": permutation_p(a, b),
            "within_noise": bool(low <= 0 <= high),
        })  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> pd.DataFrame:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="pendulum")
    parser.add_argument("--algo", default="mpac")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--steps-per-epoch", type=int, default=1000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--runs-dir", type=Path, default=Path("/tmp/mpac-precision"))
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    args = parser.parse_args(argv)
    base = [f"env={args.env}", f"algo={args.algo}", f"budget.epochs={args.epochs}",
            f"budget.steps_per_epoch={args.steps_per_epoch}",
            f"budget.eval_episodes={args.eval_episodes}"]  # fmt: skip
    jobs = [(p, s) for s in range(args.seeds) for p in PRECISIONS]
    start = time.perf_counter()

    def run(job: tuple[str, int]) -> pd.DataFrame:
        precision, seed = job
        run_dir = args.runs_dir / f"{args.env}-{args.algo}-{precision}-seed{seed}"
        curve = train(run_dir, [*base, f"seed={seed}", f"precision={precision}"])
        return curve.assign(precision=precision, seed=seed)

    with ThreadPoolExecutor(args.jobs) as pool:
        curves = pd.concat(list(pool.map(run, jobs)), ignore_index=True)
    runs = pd.DataFrame([
        {"precision": p, "seed": s, **scores(c), "sps": float(c.sps.iloc[1:].median())}
        for (p, s), c in curves.groupby(["precision", "seed"])
    ])  # fmt: skip
    summary = pd.DataFrame(compare(runs))
    args.out.mkdir(parents=True, exist_ok=True)
    keep = ["precision", "seed", "epoch", "env_steps", "eval_return_mean", "sps"]
    curves[keep].to_csv(args.out / "precision_curves.csv", index=False)
    summary.to_csv(args.out / "precision.csv", index=False)
    sps = runs.groupby("precision").sps.median()
    mean_curve = curves.groupby(["precision", "epoch"]).eval_return_mean.mean().unstack(0)
    step = max(1, len(mean_curve) // 10)
    text = "\n".join([
        f"# fp32 vs bf16 autocast: {args.env}, {args.algo}, {args.seeds} seeds, "
        f"{args.epochs} x {args.steps_per_epoch} steps x envs",
        "", f"Command: `python -m bench.precision {' '.join(argv)}`", "",
        f"Median training steps/s (threads=1, {args.jobs} jobs at once, shared machine): "
        f"fp32 {sps.get('fp32', float('nan')):.0f}, bf16 {sps.get('bf16', float('nan')):.0f}. "
        f"This invocation took {time.perf_counter() - start:.0f} s (finished runs are reused).",
        "",
        "Mean evaluation return over seeds, by epoch (how far learning got in this budget):", "",
        mean_curve.iloc[::step].T.to_markdown(floatfmt=".0f"), "",
        "Per run:", "", runs.to_markdown(index=False, floatfmt=".1f"), "",
        "bf16 - fp32 (final: mean of the last 3 evaluations; auc: mean of evaluations 1..):", "",
        summary.to_markdown(index=False, floatfmt=".3f"), "",
    ])  # fmt: skip
    (args.out / "precision.md").write_text(text)
    print(text)
    return summary


if __name__ == "__main__":
    main()
