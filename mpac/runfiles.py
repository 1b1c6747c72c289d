"""A run's files in ``run_dir``: what each holds and how it is written.

- ``config.yaml``: the resolved config, written when the run starts;
- ``metrics.csv``: a row per evaluation (:func:`metrics_csv`), rewritten whole after each;
- ``checkpoint.pt``: what a killed run resumes from (:func:`save_checkpoint`,
  :func:`load_checkpoint`), replaced after every epoch and removed once the run is published.
  It holds tensors and plain types only (NumPy arrays as tensors, see :func:`to_plain`) and is
  loaded with ``torch.load(weights_only=True)``: a checkpoint left in a shared directory can
  carry no code that a resume would run;
- ``policy.pt`` then ``summary.json`` (:func:`run_summary`): the final policy and score, written
  last by :func:`publish`; ``summary.json``'s presence marks a complete run.

Every file is renamed into place whole (:func:`mpac.runio.atomic_write`), so a reader, or a
run killed at any moment, never sees half of one.
"""

from __future__ import annotations

import csv
import io
import json
import math
import pickle
import sys
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Literal

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from mpac.config import config_hash
from mpac.identity import code_identity, run_kind
from mpac.runio import (
    atomic_write,
    code_version,
    demos_digest,
    file_digests,
    machine_info,
    write_json,
    write_text,
)

CHECKPOINT = "checkpoint.pt"
REFUSED = "checkpoint.pt.refused"  # a checkpoint that would not load safely, kept to look at
NDARRAY = "__ndarray__"  # to_plain's mark of a NumPy array stored as a tensor
TIMING_COLUMNS = ("wall_s", "sps")  # metrics.csv columns that depend on the machine's load
DIGESTED = ("metrics.csv", "config.yaml")  # the files summary.json records the sha256 of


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


def to_plain(obj: object) -> object:
    """``obj`` with every NumPy array as ``{NDARRAY: tensor}`` and NumPy scalars as Python's,
    so that ``torch.load(weights_only=True)`` reads it back (it refuses NumPy's own objects);
    dicts, lists and tuples keep their type. :func:`from_plain` undoes it."""
    if isinstance(obj, np.ndarray):
        return {NDARRAY: torch.from_numpy(np.ascontiguousarray(obj).copy())}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return type(obj)((k, to_plain(v)) for k, v in obj.items())
    if isinstance(obj, list | tuple):
        return type(obj)(to_plain(v) for v in obj)
    return obj


def from_plain(obj: object) -> object:
    if isinstance(obj, dict):
        if len(obj) == 1 and NDARRAY in obj:
            return obj[NDARRAY].numpy()
        return type(obj)((k, from_plain(v)) for k, v in obj.items())
    if isinstance(obj, list | tuple):
        return type(obj)(from_plain(v) for v in obj)
    return obj


def run_identity(cfg: DictConfig) -> str:
    """What a checkpoint or a finished run must carry to be this config's run: its config hash
    and the identity of the code its kind executes (:func:`mpac.identity.code_identity`)."""
    return f"{config_hash(cfg)}+{code_identity(run_kind(cfg))}"


def summary_identity(summary: dict) -> str:
    """:func:`run_identity` of the run a ``summary.json`` (:func:`run_summary`) is of."""
    return f"{summary.get('config_hash')}+{summary.get('code_identity')}"


@dataclass(frozen=True)
class Occupant:
    """What a ``run_dir`` holds before a run starts there (:func:`occupant`).

    ``kind`` is ``"none"`` (nothing a run would lose: no run files, or this config's checkpoint
    to resume, or its first files before any epoch ended), ``"done"`` (this config's finished
    run) or ``"other"`` (another config's or other code's run, which a new run would replace);
    ``what`` says it in words, for one line."""

    kind: Literal["none", "done", "other"]
    what: str = ""


def _described(summary: dict) -> str:
    seed = summary.get("seed")
    return ", ".join(str(x) for x in (summary.get("env"), summary.get("algo"),
                                      None if seed is None else f"seed {seed}") if x)  # fmt: skip


def peek_checkpoint(run_dir: Path) -> dict | None:
    """The checkpoint's plain fields (its tensors mapped, not read), or None where there is none
    or it will not load safely (:func:`load_checkpoint` says why when the run starts)."""
    try:
        return torch.load(run_dir / CHECKPOINT, weights_only=True, map_location="cpu", mmap=True)
    except Exception:  # missing, an object, a corrupt file
        return None


def occupant(run_dir: Path, cfg: DictConfig) -> Occupant:
    """What ``run_dir`` holds that a run of ``cfg`` would resume, find done or replace.

    Read before anything is built or written: the summary (a finished run), else the checkpoint's
    identity (loaded lazily, ``mmap``: its tensors are not read), else ``config.yaml`` (a run
    killed before its first epoch ended). A checkpoint that will not load is left to
    :func:`load_checkpoint`, which says so and starts afresh."""
    identity = run_identity(cfg)
    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        try:
            summary = json.loads(summary_path.read_text())
        except (ValueError, OSError):
            return Occupant("other", "an unreadable summary.json")
        if not isinstance(summary, dict):
            return Occupant("other", "a summary.json that is no run's")
        if summary_identity(summary) == identity:
            score = summary.get("final_score")
            return Occupant("done", f"final score {score:.2f}" if isinstance(score, float) else "")
        same_config = summary.get("config_hash") == config_hash(cfg)
        other = "this config made by other code" if same_config else "another config"
        return Occupant("other", f"a finished run of {other} ({_described(summary)})")
    if (run_dir / CHECKPOINT).exists():
        state = peek_checkpoint(run_dir)
        if state is None or state.get("config_hash") == identity:  # unloadable: load_checkpoint's
            return Occupant("none")
        return Occupant("other", f"a checkpoint of another config or code, after epoch "
                                 f"{state.get('epoch')}")  # fmt: skip
    config_path = run_dir / "config.yaml"
    if config_path.exists():
        try:
            same = config_hash(OmegaConf.load(config_path)) == config_hash(cfg)
        except Exception:  # any YAML or OmegaConf error: a config.yaml of something else
            same = False
        if same:
            return Occupant("none")
    found = [name for name in ("config.yaml", "metrics.csv", "policy.pt")
             if (run_dir / name).exists()]  # fmt: skip
    if found:
        return Occupant("other", f"the files of another run ({', '.join(found)})")
    return Occupant("none")


def save_checkpoint(run_dir: Path, state: dict) -> None:
    plain = to_plain(state)
    atomic_write(run_dir / CHECKPOINT, lambda f: torch.save(plain, f), mode="wb")


def load_checkpoint(run_dir: Path, cfg_hash: str) -> dict | None:
    """The run's last checkpoint, if it is of this very config and code; else None (afresh).

    It is loaded with ``weights_only=True``: tensors and plain types, nothing that runs code.
    A checkpoint holding anything else (a pickled object) is refused, renamed to ``REFUSED``
    for whoever wants to look at it, and the run starts afresh."""
    path = run_dir / CHECKPOINT
    if not path.exists():
        return None
    try:
        state = from_plain(torch.load(path, weights_only=True, map_location="cpu"))
    except pickle.UnpicklingError as exc:  # what weights_only raises for an object
        first = next((ln for ln in str(exc).splitlines() if "global" in ln.lower()), "")
        path.replace(run_dir / REFUSED)
        print(f"mpac.train: refusing checkpoint {path}: it holds objects other than tensors and "
              f"plain types, which loading would run ({first.strip() or type(exc).__name__}); "
              f"kept as {REFUSED}, starting afresh", file=sys.stderr)  # fmt: skip
        return None
    except Exception as exc:  # a checkpoint is renamed into place whole, but be safe
        print(f"mpac.train: ignoring unreadable checkpoint {path}: {exc}", file=sys.stderr)
        return None
    if state.get("config_hash") != cfg_hash:
        print(f"mpac.train: {path} is of another config or code; starting afresh", file=sys.stderr)
        return None
    return state


def run_summary(cfg: DictConfig, rows: list[dict], *, env_steps: int, updates: int,
                wall_s: float, resumed: bool, device: str, precision: str,
                versions: dict[str, str]) -> dict:  # fmt: skip
    """``summary.json``: the final score (the last evaluation) and what made it."""
    last = rows[-1]
    # the demonstrations read, by content: a run is stale once its file is another
    demos = {"demos_sha256": demos_digest(cfg.demos)} if cfg.get("demos") else {}
    return {
        **demos,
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
        "code_identity": code_identity(run_kind(cfg)),
        "versions": versions,
        "machine": machine_info(),
        "device": device,
        "precision": precision,  # as computed (config.yaml: as asked; auto picks by machine)
        "threads": cfg.threads,
        "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def publish(run_dir: Path, policy: dict, summary: dict) -> None:
    """The final files: ``policy.pt``, then ``summary.json`` (the mark of a complete run)."""
    atomic_write(run_dir / "policy.pt", lambda f: torch.save(policy, f), mode="wb")
    write_json(run_dir / "summary.json", {**summary, "files": file_digests(run_dir, DIGESTED)})
    (run_dir / CHECKPOINT).unlink(missing_ok=True)
