"""Experiment tracking, optional: ``logger=[csv,tensorboard,wandb]`` (default ``[csv]``).

``metrics.csv`` is written by :mod:`mpac.train` whatever is chosen and stays the source of truth;
a tracker only mirrors it. Each metrics row goes out under its ``metrics.csv`` column names with
``env_steps`` as the step; per-update scalars (losses, lambda, violation) go out under
``update/<name>``, averaged over :data:`UPDATE_WINDOW` updates so a tracker costs little.

- ``tensorboard``: event files in ``<run_dir>/tensorboard/``
  (``tensorboard --logdir <run_dir>/tensorboard``).
- ``wandb``: an offline run in ``<run_dir>/wandb/`` (no network; ``wandb sync <that dir>``
  uploads it later). Set ``WANDB_MODE`` yourself to choose another mode.

The logger is not part of a run's identity (:func:`mpac.config.config_hash`): a run made with
TensorBoard on is the same run, and it resumes from a checkpoint made without.
"""

from __future__ import annotations

import importlib.util
import math
import os
from pathlib import Path
from typing import Protocol

from omegaconf import DictConfig, OmegaConf

LOGGERS = ("csv", "tensorboard", "wandb")
PACKAGES = {"tensorboard": "tensorboard", "wandb": "wandb"}  # logger -> what it imports
INSTALL = "pip install -e '.[tracking]'"
UPDATE_WINDOW = 10  # updates averaged into one logged point


def scalars_of(row: dict) -> dict[str, float]:
    """The row's numbers that a tracker can plot: finite ints and floats (an empty cell of
    ``metrics.csv``, a NaN here, has no point), ``env_steps`` aside as the step."""
    return {
        k: float(v)
        for k, v in row.items()
        if k != "env_steps" and isinstance(v, int | float) and math.isfinite(v)
    }


def missing_package(logger: str) -> str | None:
    """The package ``logger`` needs that is not installed, if any (checked before a run)."""
    package = PACKAGES.get(logger)
    return package if package and importlib.util.find_spec(package) is None else None


class Tracker(Protocol):
    def log_row(self, row: dict, step: int) -> None: ...
    def log_update(self, scalars: dict[str, float], step: int) -> None: ...
    def close(self) -> None: ...


class CsvTracker:
    """``metrics.csv`` is the driver's: nothing more to do."""

    def log_row(self, row: dict, step: int) -> None:
        pass

    def log_update(self, scalars: dict[str, float], step: int) -> None:
        pass

    def close(self) -> None:
        pass


class TensorBoardTracker:
    def __init__(self, run_dir: Path, resume_step: int | None):
        from torch.utils.tensorboard import SummaryWriter

        # purge_step: after a resume, hide what a killed process logged past the checkpoint
        purge = None if resume_step is None else resume_step + 1
        self.writer = SummaryWriter(str(run_dir / "tensorboard"), purge_step=purge)

    def log_row(self, row: dict, step: int) -> None:
        for key, value in scalars_of(row).items():
            self.writer.add_scalar(key, value, step)
        self.writer.flush()  # a row per epoch: cheap, and visible at once in TensorBoard

    def log_update(self, scalars: dict[str, float], step: int) -> None:
        for key, value in scalars.items():
            self.writer.add_scalar(key, value, step)

    def close(self) -> None:
        self.writer.close()


class WandbTracker:
    def __init__(self, cfg: DictConfig, run_dir: Path, group: str):
        os.environ.setdefault("WANDB_MODE", "offline")  # the user's own choice wins
        os.environ.setdefault("WANDB_ERROR_REPORTING", "false")  # no crash reports (Sentry)
        import wandb

        self.wandb = wandb
        self.run = wandb.init(
            project="mpac",
            dir=str(run_dir),
            name=str(run_dir),
            group=group,  # the seeds of one variant together
            config=OmegaConf.to_container(cfg, resolve=True, enum_to_str=True),
            mode=os.environ["WANDB_MODE"],
            # no git, code, system stats or machine probes (some ask a cloud metadata server)
            settings=wandb.Settings(
                disable_git=True,
                disable_code=True,
                save_code=False,
                console="off",
                x_disable_stats=True,
                x_disable_meta=True,
                x_disable_machine_info=True,
                quiet=True,
            ),
            reinit="create_new",
        )
        self.run.define_metric("*", step_metric="env_steps")  # charts over env steps

    def log_row(self, row: dict, step: int) -> None:
        self.run.log({**scalars_of(row), "env_steps": step})

    def log_update(self, scalars: dict[str, float], step: int) -> None:
        self.run.log({**scalars, "env_steps": step})

    def close(self) -> None:
        self.run.finish()


class Trackers:
    """The chosen trackers behind one :class:`Tracker`; per-update scalars are averaged over
    :data:`UPDATE_WINDOW` updates and logged at the window's last step."""

    def __init__(self, trackers: list[Tracker]):
        self.trackers = [t for t in trackers if not isinstance(t, CsvTracker)]
        self._sums: dict[str, float] = {}
        self._count = 0

    @property
    def wants_updates(self) -> bool:
        """False with ``logger=[csv]``: the trainer then computes nothing for us."""
        return bool(self.trackers)

    def log_row(self, row: dict, step: int) -> None:
        for tracker in self.trackers:
            tracker.log_row(row, step)

    def log_update(self, scalars: dict[str, float], step: int) -> None:
        for key, value in scalars.items():
            self._sums[key] = self._sums.get(key, 0.0) + value
        self._count += 1
        if self._count < UPDATE_WINDOW:
            return
        means = {f"update/{k}": v / self._count for k, v in self._sums.items()}
        self._sums, self._count = {}, 0
        for tracker in self.trackers:
            tracker.log_update(means, step)

    def close(self) -> None:
        for tracker in self.trackers:
            tracker.close()


def open_trackers(cfg: DictConfig, run_dir: Path, resume_step: int | None = None,
                  group: str = "") -> Trackers:  # fmt: skip
    """The trackers of ``cfg.logger`` (validated by :mod:`mpac.config`), writing in ``run_dir``;
    ``resume_step``: the env step of the last row of the checkpoint a run resumes from;
    ``group``: what groups runs in W&B (the run driver passes the config hash without the seed)."""
    made: list[Tracker] = []
    for name in cfg.logger:
        if name == "csv":
            made.append(CsvTracker())
        elif name == "tensorboard":
            made.append(TensorBoardTracker(run_dir, resume_step))
        elif name == "wandb":
            made.append(WandbTracker(cfg, run_dir, group))
        else:  # mpac.config refuses it first
            raise ValueError(f"unknown logger {name!r}; known: {', '.join(LOGGERS)}")
    return Trackers(made)


def update_scalars(losses: dict[str, float], violations: dict[str, float],
                   lambdas: dict[str, float]) -> dict[str, float]:  # fmt: skip
    """One update's scalars, named as their ``metrics.csv`` columns (``loss/policy``, ...)."""
    scalars = {f"loss/{k}": v for k, v in losses.items()}
    scalars.update({f"violation/{k}": v for k, v in violations.items()})
    scalars.update({f"lambda/{k}": v for k, v in lambdas.items()})
    return scalars
