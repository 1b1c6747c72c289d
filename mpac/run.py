"""The run driver: :func:`run` trains any :class:`mpac.learner.Learner` to ``run_dir``.

One driver for our trainer and the peers alike: checkpoint resume, an evaluation and a
``metrics.csv`` row after every epoch, a checkpoint renamed into place after it, progress on
stderr, and the summary and policy published at the end (the files: :mod:`mpac.runfiles`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from omegaconf import DictConfig

from mpac.config import config_hash
from mpac.learner import EpochStats, Learner
from mpac.runfiles import (
    load_checkpoint,
    publish,
    run_identity,
    run_summary,
    save_checkpoint,
    write_config,
    write_metrics,
)
from mpac.tracking import Trackers, open_trackers


def progress_mode(requested: str) -> str:
    if requested == "auto":
        return "bar" if sys.stderr.isatty() else "log"
    return requested


def run(learner: Learner, cfg: DictConfig, *, started: float | None = None) -> dict:
    """Train ``learner`` (built from ``cfg``, nothing written yet) for the budget's epochs,
    resuming from ``run_dir``'s checkpoint if it is of this config; returns the summary.

    Every epoch ends with ``metrics.csv`` and ``checkpoint.pt`` renamed into place; the
    checkpoint carries the rows so far, so a run killed at any moment continues from its last
    epoch with the earlier rows unchanged. ``summary.json`` is written last: its presence means
    the run is complete. ``started`` (a ``time.perf_counter()``) is when building the learner
    began, so that the summary's ``wall_s`` counts it."""
    started = time.perf_counter() if started is None else started
    run_dir = Path(cfg.run_dir)
    # a checkpoint of other code is not resumed: a run is made by one identity (mpac.identity)
    cfg_hash = run_identity(cfg)
    checkpoint = load_checkpoint(run_dir, cfg_hash)
    run_dir.mkdir(parents=True, exist_ok=True)
    for stale in ("summary.json", "policy.pt"):
        (run_dir / stale).unlink(missing_ok=True)
    rows: list[dict] = []
    start_epoch, wall_s_before = 1, 0.0
    if checkpoint is not None:
        epoch = checkpoint["epoch"]
        exact = learner.load_state_dict(checkpoint["trainer"], epoch)
        rows, start_epoch, wall_s_before = checkpoint["rows"], epoch + 1, checkpoint["wall_s"]
        how = "exactly" if exact else "re-seeding the envs (they cannot be snapshotted)"
        print(f"mpac.train: resuming {run_dir} after epoch {epoch}, {how}", file=sys.stderr)
    # afresh: an earlier metrics.csv stays until this run's first row replaces it whole
    write_config(run_dir, cfg)
    # tracking (mpac.tracking): mirrors metrics.csv, plus per-update scalars if a tracker wants
    tracker = open_trackers(cfg, run_dir, resume_step=rows[-1]["env_steps"] if rows else None,
                            group=config_hash(cfg, ignore_seed=True))  # fmt: skip
    if tracker.wants_updates:
        learner.on_update = tracker.log_update
    try:
        _train_epochs(learner, cfg, run_dir, rows, start_epoch, wall_s_before, cfg_hash, tracker)
    finally:
        tracker.close()  # flush what was logged, even of a failed run
    summary = run_summary(
        cfg, rows, env_steps=learner.env_steps, updates=learner.updates,
        wall_s=wall_s_before + time.perf_counter() - started, resumed=checkpoint is not None,
        device=str(learner.device), precision=learner.precision, versions=learner.versions(),
    )  # fmt: skip
    publish(run_dir, learner.final_policy(), summary)
    return summary


def _train_epochs(learner: Learner, cfg: DictConfig, run_dir: Path, rows: list[dict],
                  start_epoch: int, wall_s_before: float, cfg_hash: str,
                  tracker: Trackers) -> None:  # fmt: skip
    """The epochs from ``start_epoch``: each ends with its metrics row (in ``metrics.csv``,
    then the trackers) and a checkpoint."""

    def add_row(row: dict) -> None:
        rows.append(row)
        write_metrics(run_dir, rows)
        tracker.log_row(row, row["env_steps"])  # after metrics.csv, its source

    epochs = cfg.budget.epochs
    progress = progress_mode(cfg.progress)
    start = time.perf_counter() - wall_s_before
    if start_epoch == 1:
        add_row(learner.metrics_row(0, EpochStats(), 0.0, 0.0))
    bar = None
    if progress == "bar":
        from tqdm import tqdm

        per_epoch = cfg.budget.steps_per_epoch * cfg.env.num_envs
        bar = tqdm(total=epochs * per_epoch, initial=(start_epoch - 1) * per_epoch,
                   unit="step", unit_scale=True)  # fmt: skip
    for epoch in range(start_epoch, epochs + 1):
        stats = EpochStats()
        epoch_start, steps_before = time.perf_counter(), learner.env_steps
        learner.train_epoch(stats, bar.update if bar is not None else lambda n: None)
        sps = (learner.env_steps - steps_before) / max(time.perf_counter() - epoch_start, 1e-9)
        row = learner.metrics_row(epoch, stats, time.perf_counter() - start, sps)
        add_row(row)
        save_checkpoint(run_dir, {"config_hash": cfg_hash, "epoch": epoch, "rows": rows,
                                  "wall_s": time.perf_counter() - start,
                                  "trainer": learner.state_dict()})  # fmt: skip
        if bar is not None:
            bar.set_postfix(eval=f"{row['eval_return_mean']:.1f}", sps=f"{sps:.0f}")
        elif progress == "log":
            lambdas = " ".join(f"{k}={v:.4f}" for k, v in row.items() if k.startswith("lambda/"))
            print(
                f"epoch {epoch}/{epochs} env_steps={row['env_steps']} sps={sps:.0f} "
                f"eval={row['eval_return_mean']:.2f}±{row['eval_return_std']:.2f} {lambdas}"
                .rstrip(), file=sys.stderr, flush=True,
            )  # fmt: skip
    if bar is not None:
        bar.close()
