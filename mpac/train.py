"""Train one run: ``python -m mpac.train env=pendulum algo=mpac seed=0 run_dir=runs/x``.

Any Hydra override of ``mpac/conf`` works (``preferences=[entropy,conserve]``,
``preferences.entropy.threshold=1.5``, ``budget.epochs=3``, ``device=cpu``). ``--cfg`` prints the
resolved config and exits. Bad input exits with status 2 and one line, before ``run_dir`` exists.

Writes to ``run_dir``: ``config.yaml`` (resolved), ``metrics.csv`` (a row per evaluation),
``summary.json`` (the final score and what made it) and ``policy.pt`` (the final checkpoint).
``algo=sb3_a2c`` trains Stable-Baselines3's A2C with our a2c's settings (:mod:`mpac.peers.sb3`).
"""

from __future__ import annotations

import csv
import io
import math
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from mpac.config import ConfigError, compose_config, config_hash
from mpac.runio import (
    atomic_write,
    code_version,
    library_versions,
    machine_info,
    write_json,
    write_text,
)
from mpac.tracking import open_trackers
from mpac.trainer import NonFiniteError, Trainer, progress_mode, run_epochs

TIMING_COLUMNS = ("wall_s", "sps")


def metrics_csv(rows: list[dict]) -> str:
    columns: list[str] = []
    for row in rows:
        columns += [c for c in row if c not in columns]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else v)
                         for k, v in row.items()})  # fmt: skip
    return buffer.getvalue()


CHECKPOINT = "checkpoint.pt"


def load_checkpoint(run_dir: Path, cfg_hash: str) -> dict | None:
    """The run's last checkpoint, if it is of this very config; else None (start afresh)."""
    path = run_dir / CHECKPOINT
    if not path.exists():
        return None
    try:
        state = torch.load(path, weights_only=False, map_location="cpu")
    except Exception as exc:  # a checkpoint is renamed into place whole, but be safe
        print(f"mpac.train: ignoring unreadable checkpoint {path}: {exc}", file=sys.stderr)
        return None
    if state.get("config_hash") != cfg_hash:
        print(f"mpac.train: {path} is of another config; starting afresh", file=sys.stderr)
        return None
    return state


def run_summary(cfg: DictConfig, rows: list[dict], *, env_steps: int, updates: int,
                wall_s: float, resumed: bool, device: str,
                versions: dict[str, str]) -> dict:  # fmt: skip
    """``summary.json``: the final score (the last evaluation) and what made it."""
    last = rows[-1]
    return {
        "env": cfg.env.name,
        "algo": cfg.algo.name,
        "preferences": list(cfg.preferences),
        "seed": cfg.seed,
        "scale": cfg.scale,
        "budget": OmegaConf.to_container(cfg.budget),
        "final_score": last["eval_return_mean"],
        "final_score_std": last["eval_return_std"],
        "final_lambdas": {k: last[f"lambda/{k}"] for k in cfg.preferences},
        "env_steps": env_steps,
        "updates": updates,
        "wall_s": round(wall_s, 3),
        "resumed": resumed,
        "config_hash": config_hash(cfg),
        "code_version": code_version(),
        "versions": versions,
        "machine": machine_info(),
        "device": device,
        "threads": cfg.threads,
        "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def publish(run_dir: Path, policy: dict, summary: dict) -> None:
    """The final files: ``policy.pt``, then ``summary.json`` (the mark of a complete run)."""
    atomic_write(run_dir / "policy.pt", lambda f: torch.save(policy, f), mode="wb")
    write_json(run_dir / "summary.json", summary)
    (run_dir / CHECKPOINT).unlink(missing_ok=True)


PEERS = {"sb3_a2c": "pip install -e '.[bench]'"}  # another library's algorithm: how to get it


def train_peer(cfg: DictConfig) -> dict:
    """A peer algorithm (:mod:`mpac.peers`); ConfigError where its library is not installed."""
    try:
        from mpac.peers.sb3 import train_sb3_a2c
    except ModuleNotFoundError as exc:
        if (exc.name or "").partition(".")[0] != "stable_baselines3":
            raise
        raise ConfigError(
            f"algo={cfg.algo.name} needs Stable-Baselines3, which is not installed: "
            f"{PEERS[cfg.algo.name]}"
        ) from exc
    return train_sb3_a2c(cfg)


def train(cfg: DictConfig) -> dict:
    """Run training for a validated config, resuming from run_dir's checkpoint if there is one.

    Every epoch ends with ``metrics.csv`` and ``checkpoint.pt`` renamed into place; the
    checkpoint carries the rows so far, so a run killed at any moment continues from its last
    epoch with the earlier rows unchanged. ``summary.json`` is written last: its presence means
    the run is complete. A peer algorithm (``algo=sb3_a2c``) goes to :func:`train_peer`."""
    if cfg.algo.name in PEERS:
        return train_peer(cfg)
    started = time.perf_counter()
    trainer = Trainer(cfg)  # builds envs and networks before anything is written
    run_dir = Path(cfg.run_dir)
    cfg_hash = config_hash(cfg)
    checkpoint = load_checkpoint(run_dir, cfg_hash)
    run_dir.mkdir(parents=True, exist_ok=True)
    for stale in ("summary.json", "policy.pt"):
        (run_dir / stale).unlink(missing_ok=True)
    rows: list[dict] = []
    start_epoch, wall_s_before = 1, 0.0
    if checkpoint is not None:
        epoch = checkpoint["epoch"]
        exact = trainer.load_state_dict(checkpoint["trainer"], epoch)
        rows, start_epoch, wall_s_before = checkpoint["rows"], epoch + 1, checkpoint["wall_s"]
        how = "exactly" if exact else "re-seeding the envs (they cannot be snapshotted)"
        print(f"mpac.train: resuming {run_dir} after epoch {epoch}, {how}", file=sys.stderr)
    else:
        (run_dir / "metrics.csv").unlink(missing_ok=True)
    write_text(run_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    # tracking (mpac.tracking): mirrors metrics.csv, plus per-update scalars if a tracker wants
    tracker = open_trackers(cfg, run_dir, resume_step=rows[-1]["env_steps"] if rows else None)
    if tracker.wants_updates:
        trainer.on_update = tracker.log_update

    def on_row(row: dict) -> None:
        rows.append(row)
        write_text(run_dir / "metrics.csv", metrics_csv(rows))
        tracker.log_row(row, row["env_steps"])  # tracking: after metrics.csv, its source

    def on_epoch_end(epoch: int, wall_s: float) -> None:
        state = {"config_hash": cfg_hash, "epoch": epoch, "rows": rows, "wall_s": wall_s,
                 "trainer": trainer.state_dict()}  # fmt: skip
        atomic_write(run_dir / CHECKPOINT, lambda f: torch.save(state, f), mode="wb")

    try:
        run_epochs(trainer, on_row, on_epoch_end, progress_mode(cfg.progress), start_epoch,
                   wall_s_before)  # fmt: skip
    finally:
        tracker.close()  # tracking: flush what was logged, even of a failed run
    final = trainer.state_dict()
    final = {k: final[k] for k in ("meta", "policy", "preferences", "multipliers")}
    summary = run_summary(
        cfg, rows, env_steps=trainer.env_steps, updates=trainer.updates,
        wall_s=wall_s_before + time.perf_counter() - started, resumed=checkpoint is not None,
        device=str(trainer.device), versions=library_versions(),
    )  # fmt: skip
    publish(run_dir, final, summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    show_cfg = "--cfg" in args
    args = [a for a in args if a != "--cfg"]
    try:
        cfg = compose_config(args)
    except ConfigError as exc:
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    if show_cfg:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    try:
        train(cfg)
    except ConfigError as exc:  # e.g. a preference that refuses its demonstration file
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    except NonFiniteError as exc:
        print(f"mpac.train: numerical fault: {exc}; no result published", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
