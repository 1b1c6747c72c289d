"""What evaluation costs on ALE: its share of the committed `medium` runs, and of a paper-scale run.

    python -m bench.evaluation [--env seaquest] [--steps 300] [--repeats 3]

1. **Measured**, from each committed `medium` run's `metrics.csv`: an epoch's wall time less its
   training time (its env steps over its `sps`, which counts training only) is its evaluation;
   the share is their sum over the run's wall time.
2. **Timed here**: the evaluation loop (:func:`mpac.evaluate.evaluate`) of a fresh Nature CNN
   policy stepping 5, 10 and 20 test envs side by side for ``--steps`` steps; seconds per step
   of all envs (median of ``--repeats``). An evaluation lasts as long as its longest episode,
   every env stepping until the last is done.
3. **A paper-scale run priced** from both: training 10M agent steps at the medium runs' median
   `sps`, and 101 evaluations of 20 episodes whose longest lasts L agent steps, for L from the
   medium runs' own (their evaluation seconds over the 5-env step time) to the 27,000-step cap;
   beside it, what cheaper protocols (10 episodes; every 5th epoch) would save.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from mpac.config import compose_config
from mpac.envs import make_eval_env
from mpac.evaluate import evaluate
from mpac.networks import ActorCritic

ROOT = Path(__file__).resolve().parent.parent
PAPER = {"steps": 10_000_000, "evaluations": 101, "episodes": 20, "cap": 27_000}


def medium_shares(results: Path) -> pd.DataFrame:
    """Per committed medium run: training and evaluation minutes, and evaluation's share."""
    rows = []
    for path in sorted(results.glob("medium/runs/*/*/seed*/metrics.csv")):
        summary = json.loads((path.parent / "summary.json").read_text())
        budget, metrics = summary["budget"], pd.read_csv(path)
        steps = budget["steps_per_epoch"] * 16
        trained = metrics[metrics.epoch > 0]
        epoch_wall = trained.wall_s.diff().fillna(trained.wall_s.iloc[0] - metrics.wall_s.iloc[0])
        train = steps / trained.sps
        evaluation = epoch_wall - train
        env, variant = path.parents[2].name, path.parents[1].name
        rows.append({
            "env": env, "variant": variant, "seed": path.parent.name,
            "train_min": train.sum() / 60, "eval_min": evaluation.sum() / 60,
            "share": evaluation.sum() / trained.wall_s.iloc[-1],
            "eval_s": float(evaluation.median()), "sps": float(trained.sps.median()),
        })  # fmt: skip
    return pd.DataFrame(rows)


def step_seconds(env: str, envs: int, steps: int, repeats: int) -> float:
    """Seconds per step of ``envs`` test envs side by side, a fresh policy acting in fp32."""
    cfg = compose_config([f"env={env}", "run_dir=unused", "scale=medium"])
    vec = make_eval_env(cfg.env, envs, num_threads=1)
    torch.manual_seed(0)
    policy = ActorCritic("cnn", vec.spec.obs_shape, vec.spec.n_actions)
    generator = torch.Generator().manual_seed(0)
    times = []
    for r in range(repeats):
        start = time.perf_counter()
        seeds = list(range(r * envs, (r + 1) * envs))
        evaluate(policy, vec, torch.device("cpu"), steps, seeds=seeds, generator=generator)
        times.append((time.perf_counter() - start) / steps)
    vec.close()
    return statistics.median(times)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="seaquest")
    parser.add_argument("--steps", type=int, default=300, help="steps of each timed evaluation")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    shares = medium_shares(args.results)
    # runs at native speed only: those in emulated bf16 trained 6-8x slower, which lowers the share
    fast = shares[shares.sps > 300]
    print("1. evaluation's share of the committed medium runs (median [min, max] over runs):")
    for (env, variant), g in fast.groupby(["env", "variant"]):
        print(f"   {env} {variant}: {g.share.median():.0%} [{g.share.min():.0%}, "
              f"{g.share.max():.0%}] of {g.train_min.median() + g.eval_min.median():.0f} min "
              f"({len(g)} runs at {g.sps.median():.0f} agent steps/s)")  # fmt: skip
    per_step = {n: step_seconds(args.env, n, args.steps, args.repeats) for n in (5, 10, 20)}
    print(f"2. {args.env}, a step of n test envs side by side: "
          + ", ".join(f"n={n}: {1e3 * s:.1f} ms" for n, s in per_step.items()))  # fmt: skip
    ours = fast[(fast.env == args.env) & (fast.variant == "a2c")]
    sps = float(ours.sps.median())
    longest = float(np.median(ours.eval_s)) / per_step[5]  # the medium runs' longest episode
    train_h = PAPER["steps"] / sps / 3600
    print(f"3. a paper-scale {args.env} run: training {train_h:.1f} h at {sps:.0f} agent steps/s;"
          f" the medium runs' evaluations last about {longest:.0f} steps (longest of 5)")
    for steps in (longest, 5_000, PAPER["cap"]):
        protocols = {
            "the paper's (20 episodes, every epoch)": per_step[20] * PAPER["evaluations"],
            "10 episodes, every epoch": per_step[10] * PAPER["evaluations"],
            "20 episodes, every 5th epoch": per_step[20] * (1 + (PAPER["evaluations"] - 1) / 5),
        }
        parts = []
        for name, seconds_per_step in protocols.items():
            hours = seconds_per_step * steps / 3600
            parts.append(f"{name}: {hours:.1f} h, {hours / (hours + train_h):.0%} of the run")
        print(f"   longest episode {steps:,.0f} steps: " + "; ".join(parts))


if __name__ == "__main__":
    main()
