"""Torque preference (an env-specific one, for Pendulum): spend little torque.

``d = E_{a ~ pi(.|s)} |tau(a)|``, the expected magnitude of the torque the policy chooses, where
``tau`` maps the discrete action to its torque: ``torque_bins`` evenly spaced values in
``[-2, 2]`` (``mpac/conf/env/pendulum.yaml``, as :mod:`mpac.envs.pendulum` builds them). With
threshold ``l`` M-PAC keeps the mean |torque| at most ``l``: a bound on the effort a swing-up may
use, the kind of domain-specific preference the paper leaves to future work. The expectation over
the policy (not the sampled action's torque) makes ``d`` differentiable in the policy, as the
entropy preference's KL is. A uniform policy over 11 bins spends 12/11 = 1.09.
"""

from __future__ import annotations

import torch

from mpac.envs.pendulum import MAX_TORQUE
from mpac.networks import PolicyOutput
from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext
from mpac.rollout import Rollout


def torques(bins: int) -> torch.Tensor:
    """The torque of each discrete action: ``bins`` evenly spaced values in [-2, 2]."""
    return torch.linspace(-MAX_TORQUE, MAX_TORQUE, bins)


def expected_abs_torque(logits: torch.Tensor, torque: torch.Tensor) -> torch.Tensor:
    """``sum_a pi(a|s) |tau(a)|`` per row of ``logits``."""
    return (torch.softmax(logits, dim=-1) * torque.abs()).sum(-1)


class Torque(Preference):
    name = "torque"

    def __init__(self, cfg: PreferenceConfig, ctx: PreferenceContext):
        super().__init__(cfg, ctx)
        bins = ctx.env_cfg.get("torque_bins")
        if not bins:
            raise ValueError(
                f"torque needs an env with torque_bins (pendulum), not {ctx.spec.env_id}"
            )
        if bins != ctx.spec.n_actions:
            raise ValueError(f"torque_bins {bins} but the env has {ctx.spec.n_actions} actions")
        # a buffer: it moves with .to(device) and is rebuilt from the config, not trained
        self.register_buffer("torque", torques(bins).to(ctx.device), persistent=False)

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        return expected_abs_torque(out.logits, self.torque.to(out.logits.dtype))
