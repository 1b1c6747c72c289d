"""Conservative-update preference (Section 4): stay close to a slowly moving copy of the policy.

``d = KL(pi_theta(.|s) || pi_theta'(.|s))`` and, after every update,
``theta' <- eta * theta + (1 - eta) * theta'``. The paper does not give eta; 0.01 is our default.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch

from mpac.networks import ActorCritic, PolicyOutput
from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext
from mpac.rollout import Rollout


def categorical_kl(logits_p: torch.Tensor, logits_q: torch.Tensor) -> torch.Tensor:
    """KL(p || q) per row, for categorical distributions given by logits, in fp32 whatever
    their dtype (under bf16 autocast, log_softmax of bf16 logits would stay bf16 and round
    log q by about 0.008, giving a KL of either sign where it is 0)."""
    log_p = torch.log_softmax(logits_p.float(), dim=-1)
    log_q = torch.log_softmax(logits_q.float(), dim=-1)
    return (log_p.exp() * (log_p - log_q)).sum(-1)


@torch.no_grad()
def polyak_update(target: torch.nn.Module, source: torch.nn.Module, eta: float) -> None:
    """target <- eta * source + (1 - eta) * target, parameter by parameter."""
    for t, s in zip(target.parameters(), source.parameters(), strict=True):
        t.lerp_(s, eta)


@dataclass
class ConserveConfig(PreferenceConfig):
    eta: float = 0.01

    def check(self) -> None:
        super().check()
        if not 0.0 < self.eta <= 1.0:
            raise ValueError(f"eta must be in (0, 1], got {self.eta}")


class Conserve(Preference):
    name = "conserve"
    Config = ConserveConfig

    def __init__(self, cfg: ConserveConfig, ctx: PreferenceContext):
        super().__init__(cfg, ctx)
        self.eta = cfg.eta
        self.previous = copy.deepcopy(ctx.policy).requires_grad_(False)

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        with torch.no_grad():
            previous_logits = self.previous.logits(batch.flat_obs)
        return categorical_kl(out.logits, previous_logits)

    def after_update(self, policy: ActorCritic) -> None:
        polyak_update(self.previous, policy, self.eta)
