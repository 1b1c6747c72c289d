"""The interface every preference implements.

A preference k is a per-sample violation ``d_k(pi, s, a) >= 0`` with a threshold ``l_k``; M-PAC
keeps ``E_pi[d_k] <= l_k`` through a Lagrange multiplier (``mpac.objective``). A preference may
keep state of its own (a Polyak-averaged policy, a discriminator, a value head): as an
``nn.Module`` its trainable parameters join the policy's optimiser and everything it holds goes
into the run's checkpoint.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import torch
from torch import nn

from mpac.envs import EnvSpec
from mpac.networks import ActorCritic, PolicyOutput
from mpac.rollout import Rollout


@dataclass
class PreferenceConfig:
    """Fields every preference has. Subclass it to add a preference's own knobs."""

    threshold: float = 0.0

    def check(self) -> None:
        """Raise ValueError naming a bad value; called before any run starts."""
        if not self.threshold >= 0:  # also catches NaN
            raise ValueError(f"threshold must be a number >= 0, got {self.threshold}")


@dataclass
class PreferenceContext:
    """What a preference may use to build itself."""

    spec: EnvSpec
    env_cfg: Any
    policy: ActorCritic
    device: torch.device
    gamma: float
    demos: str | None = None  # path to a demonstration file, for preferences that need one
    seed: int = 0


class Preference(nn.Module):
    """Base class. Set ``name`` (the config key) and, if it has knobs, ``Config``."""

    name: ClassVar[str]
    Config: ClassVar[type[PreferenceConfig]] = PreferenceConfig

    def __init__(self, cfg: PreferenceConfig, ctx: PreferenceContext):
        super().__init__()
        self.cfg = cfg
        self.threshold = float(cfg.threshold)

    def prepare(self, batch: Rollout) -> dict[str, float]:
        """Before the policy update: train the preference's own models on this batch.

        Returns metrics to log (e.g. a discriminator's accuracy)."""
        return {}

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        """Per-sample d_k, shape (T*N,), differentiable in the policy parameters."""
        raise NotImplementedError

    def auxiliary_loss(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor | None:
        """A loss for the preference's own trainable heads, added to the update (or None)."""
        return None

    def after_update(self, policy: ActorCritic) -> None:
        """After the policy's optimiser step."""
