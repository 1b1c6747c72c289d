"""What the run driver (:func:`mpac.run.run`) asks of a learning algorithm: :class:`Learner`.

Our trainer (:class:`mpac.trainer.Trainer`: A2C and M-PAC) and the peers
(:mod:`mpac.peers`, e.g. Stable-Baselines3's A2C) are learners. The driver trains one an epoch
at a time, evaluates it, checkpoints it and publishes its policy; the evaluation and the
metrics row are this base class's, so every learner is evaluated and logged by the same code.
"""

from __future__ import annotations

import random
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch
from omegaconf import DictConfig
from torch import nn

from mpac.envs import VectorEnv
from mpac.evaluate import evaluate
from mpac.runio import library_versions, native_bf16
from mpac.seeding import RunSeeds


class NonFiniteError(RuntimeError):
    """A loss, gradient or multiplier became NaN or infinite."""


@dataclass
class EpochStats:
    """Running sums between two metrics rows."""

    violation_sum: dict[str, float] = field(default_factory=dict)
    updates: int = 0
    train_returns: list[float] = field(default_factory=list)
    loss_sums: dict[str, float] = field(default_factory=dict)
    extra: dict[str, float] = field(default_factory=dict)

    def add(self, name: str, value: float, into: dict[str, float]) -> None:
        into[name] = into.get(name, 0.0) + value


def pick_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("device=cuda but torch sees no CUDA device")
    return torch.device(name)


def pick_precision(name: str, device: torch.device, network: str) -> str:
    """The precision a run computes in: ``fp32`` or ``bf16`` as forced, or for ``auto`` bf16
    autocast where the device computes bf16 natively and the network is the Nature CNN (the
    MLPs gain nothing from it), fp32 elsewhere. Decided when the run starts; a resumed run keeps
    its checkpoint's. How a machine executes a run, as its instruction set is: no part of the
    run's identity."""
    if name != "auto":
        return name
    if network != "cnn":
        return "fp32"
    if device.type == "cuda":
        return "bf16" if torch.cuda.is_bf16_supported() else "fp32"
    return "bf16" if native_bf16() else "fp32"


def rng_states(eval_generator: torch.Generator) -> dict:
    """The global RNGs' states (CUDA's too, where torch has it) and the evaluation generator's,
    for a checkpoint."""
    states = {
        "torch": torch.get_rng_state(),
        "numpy": np.random.get_state(),
        "python": random.getstate(),
        "eval": eval_generator.get_state(),
    }
    if torch.cuda.is_available():  # actions are sampled on the GPU, from its generators
        states["cuda"] = torch.cuda.get_rng_state_all()
    return states


def load_rng_states(states: dict, eval_generator: torch.Generator) -> None:
    torch.set_rng_state(states["torch"])
    np.random.set_state(states["numpy"])
    random.setstate(states["python"])
    eval_generator.set_state(states["eval"])
    if "cuda" in states and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(states["cuda"])


class Learner(ABC):
    """A learning algorithm as the run driver drives it.

    A subclass sets, in its constructor (which builds envs and networks, and writes nothing):
    ``cfg``, ``device``, ``eval_env`` (:func:`mpac.envs.make_eval_env`), ``policy`` (a module
    with ``logits(obs)``, what :func:`mpac.evaluate.evaluate` samples from),
    ``seeds`` (:class:`mpac.seeding.RunSeeds`),
    ``eval_generator = seeds.generator("eval_actions")`` and ``eval_seeded = False``
    (the test env is seeded at its first reset only); and it counts ``env_steps`` and
    ``updates``."""

    cfg: DictConfig
    device: torch.device
    eval_env: VectorEnv
    policy: nn.Module
    seeds: RunSeeds
    eval_generator: torch.Generator
    eval_seeded: bool
    env_steps: int
    updates: int
    precision: str = "fp32"  # what it computes in (pick_precision), for summary.json
    # tracking (mpac.tracking): called with each update's scalars, where the learner has them
    on_update: Callable[[dict[str, float], int], None] | None = None

    @abstractmethod
    def train_epoch(self, stats: EpochStats, advance: Callable[[int], None]) -> None:
        """Train for one epoch (``budget.steps_per_epoch`` steps of every env), adding to
        ``stats``; ``advance(n)`` after each ``n`` env steps (the progress bar)."""

    @abstractmethod
    def state_dict(self) -> dict:
        """Everything needed to continue this run from the end of an epoch (a checkpoint)."""

    @abstractmethod
    def load_state_dict(self, state: dict, epoch: int) -> bool:
        """Continue from ``state``, saved after ``epoch``; returns whether exactly (the envs
        restored) or as a statistically equivalent continuation (the envs re-seeded)."""

    @abstractmethod
    def final_policy(self) -> dict:
        """``policy.pt``: ``meta``, ``policy`` (an :class:`mpac.networks.ActorCritic` state
        dict), ``preferences`` and ``multipliers``, what :func:`mpac.demos.load_policy` reads."""

    def versions(self) -> dict[str, str]:
        """The libraries that made the run, for ``summary.json``."""
        return library_versions()

    def preference_columns(self, stats: EpochStats) -> dict[str, float]:
        """The metrics row's ``lambda/``, ``violation/`` and ``threshold/`` columns (none for
        a learner without preferences)."""
        return {}

    # -- evaluation and logging, the same for every learner ----------------------------------
    def evaluate(self) -> dict[str, float]:
        n = self.cfg.budget.eval_episodes
        result = evaluate(
            self.policy, self.eval_env, self.device, self.cfg.budget.eval_max_steps,
            greedy=self.cfg.eval.greedy,
            seeds=None if self.eval_seeded else self.seeds.many("eval_envs", n),
            generator=self.eval_generator,
        )  # fmt: skip
        self.eval_seeded = True
        return {
            "eval_return_mean": result.mean,
            "eval_return_std": result.std,
            "eval_episodes": len(result.returns),
            "eval_unfinished": result.unfinished,
        }

    def metrics_row(self, epoch: int, stats: EpochStats, wall_s: float, sps: float) -> dict:
        row: dict[str, float | int] = {
            "env_steps": self.env_steps, "epoch": epoch, "updates": self.updates,
            "wall_s": round(wall_s, 3), "sps": round(sps, 1),
        }  # fmt: skip
        row.update(self.evaluate())
        returns = stats.train_returns
        row["train_return_mean"] = float(np.mean(returns)) if returns else float("nan")
        row["train_episodes"] = len(returns)
        for key in ("policy", "value", "entropy"):
            total = stats.loss_sums.get(key)
            row[f"loss/{key}"] = total / stats.updates if stats.updates else float("nan")
        row.update(self.preference_columns(stats))
        row.update(stats.extra)
        return row
