"""A run's files in ``run_dir``: what each holds and how it is written.

- ``config.yaml``: the resolved config, written when the run starts;
- ``metrics.csv``: a row per evaluation (:func:`metrics_csv`), rewritten whole after each;
- ``checkpoint.pt``: what a killed run resumes from (:func:`save_checkpoint`,
  :func:`load_checkpoint`), replaced after every epoch and removed once the run is published;
- ``policy.pt`` then ``summary.json`` (:func:`run_summary`): the final policy and score, written
  last by :func:`publish`; ``summary.json``'s presence marks a complete run.

Every file is renamed into place whole (:func:`mpac.runio.atomic_write`), so a reader, or a
run killed at any moment, never sees half of one.
"""

from __future__ import annotations

import csv
import io
import math
import sys
from datetime import UTC, datetime
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from mpac.config import config_hash
from mpac.numerics import numerics_version
from mpac.runio import atomic_write, code_version, machine_info, write_json, write_text

CHECKPOINT = "checkpoint.pt"
TIMING_COLUMNS = ("wall_s", "sps")  # metrics.csv columns that depend on the machine's load


def metrics_csv(rows: list[dict]) -> str:
    """The rows as CSV, columns in order of first appearance; NaN as an empty cell."""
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


def write_metrics(run_dir: Path, rows: list[dict]) -> None:
    write_text(run_dir / "metrics.csv", metrics_csv(rows))


def write_config(run_dir: Path, cfg: DictConfig) -> None:
    write_text(run_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))


def save_checkpoint(run_dir: Path, state: dict) -> None:
    atomic_write(run_dir / CHECKPOINT, lambda f: torch.save(state, f), mode="wb")


def load_checkpoint(run_dir: Path, cfg_hash: str) -> dict | None:
    """The run's last checkpoint, if it is of this very config and code; else None (afresh)."""
    path = run_dir / CHECKPOINT
    if not path.exists():
        return None
    try:
        state = torch.load(path, weights_only=False, map_location="cpu")
    except Exception as exc:  # a checkpoint is renamed into place whole, but be safe
        print(f"mpac.train: ignoring unreadable checkpoint {path}: {exc}", file=sys.stderr)
        return None
    if state.get("config_hash") != cfg_hash:
        print(f"mpac.train: {path} is of another config or code; starting afresh", file=sys.stderr)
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
        "numerics_version": numerics_version(),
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
