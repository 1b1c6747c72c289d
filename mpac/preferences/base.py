"""The interface every preference implements.

A preference k is a per-sample violation ``d_k(pi, s, a) >= 0`` with a threshold ``l_k``; M-PAC
keeps ``E_pi[d_k] <= l_k`` through a Lagrange multiplier (``mpac.objective``). A preference may
keep state of its own (a Polyak-averaged policy, a discriminator, a value head): as an
``nn.Module`` everything it holds goes into the run's checkpoint. The heads that its
``auxiliary_loss`` trains with the policy it names in ``trained_with_policy`` (they join the
policy's optimiser); a model it trains itself (GAIL's discriminator) has its own optimiser.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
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
    """Base class. Set ``name`` (the config key) and, if it has knobs, ``Config``.

    ``needs_demonstrations``: the preference reads ``ctx.demos``; the workflow then makes an
    env's demonstrations (``sweeps/demonstrations.yaml``) before any run that uses it."""

    name: ClassVar[str]
    Config: ClassVar[type[PreferenceConfig]] = PreferenceConfig
    needs_demonstrations: ClassVar[bool] = False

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

    def trained_with_policy(self) -> list[nn.Parameter]:
        """The parameters the policy's optimiser steps, through ``auxiliary_loss``: none unless a
        preference has heads of its own."""
        return []

    def after_update(self, policy: ActorCritic) -> None:
        """After the policy's optimiser step."""

    def training_state(self) -> dict[str, Any]:
        """What a checkpoint needs beyond ``state_dict()``: by default the state of every
        optimiser and random generator the preference holds, directly or one object deep
        (e.g. a demonstration sampler's generator). Override for anything else."""
        return {path: _get_state(value) for path, value in _stateful(self)}

    def load_training_state(self, state: dict[str, Any]) -> None:
        for path, value in _stateful(self):
            if path in state:
                _set_state(value, state[path])


_STATEFUL = (torch.optim.Optimizer, torch.Generator, np.random.Generator)


def _stateful(obj: object, prefix: str = "", depth: int = 2):
    """(path, value) of optimisers and generators among ``obj``'s attributes."""
    for key, value in sorted(vars(obj).items()):
        if isinstance(value, _STATEFUL):
            yield prefix + key, value
        elif depth > 1 and hasattr(value, "__dict__") and not isinstance(value, nn.Module | type):
            yield from _stateful(value, f"{prefix}{key}.", depth - 1)


def _get_state(value: Any) -> Any:
    if isinstance(value, torch.optim.Optimizer):
        return value.state_dict()
    if isinstance(value, torch.Generator):
        return value.get_state()
    return value.bit_generator.state


def _set_state(value: Any, state: Any) -> None:
    if isinstance(value, torch.optim.Optimizer):
        value.load_state_dict(state)
    elif isinstance(value, torch.Generator):
        value.set_state(state)
    else:
        value.bit_generator.state = state
