"""The losses: A2C's, and M-PAC's saddle point on top of it (Section 3, last equation).

    min_theta max_lambda  E_pi[ -A(s, a) + sum_k lambda_k (d_k(pi, s, a) - l_k) ]

theta descends the Lagrangian with every lambda_k held constant; each lambda_k ascends it by
projected plain SGD, ``lambda_k <- max(0, lambda_k + lr * (mean d_k - l_k))``.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from mpac.networks import PolicyOutput


@dataclass
class A2CLoss:
    total: torch.Tensor
    policy: torch.Tensor
    value: torch.Tensor
    entropy: torch.Tensor


def a2c_loss(
    out: PolicyOutput,
    actions: torch.Tensor,
    returns: torch.Tensor,
    entropy_coef: float,
    value_coef: float,
) -> A2CLoss:
    """``E[-A log pi(a|s)] + c_v E[(R - V)^2] - beta H(pi)``, the advantage detached."""
    dist = out.dist
    advantages = (returns - out.value).detach()
    policy_loss = -(advantages * dist.log_prob(actions)).mean()
    value_loss = (returns - out.value).pow(2).mean()
    entropy = dist.entropy().mean()
    total = policy_loss + value_coef * value_loss - entropy_coef * entropy
    return A2CLoss(total, policy_loss, value_loss, entropy)


def mpac_loss(
    a2c: torch.Tensor,
    violations: dict[str, torch.Tensor],
    multipliers: dict[str, float],
    thresholds: dict[str, float],
) -> torch.Tensor:
    """The Lagrangian that theta descends: A2C's loss plus sum_k lambda_k (E[d_k] - l_k)."""
    penalty = sum(multipliers[k] * (d.mean() - thresholds[k]) for k, d in violations.items())
    return a2c + penalty


class LagrangeMultipliers:
    """One lambda_k >= 0 per preference, updated by projected gradient ascent (plain SGD)."""

    def __init__(self, thresholds: dict[str, float], lr: float, init: float = 0.0):
        if lr < 0 or init < 0:
            raise ValueError(f"lambda lr and init must be >= 0, got lr={lr}, init={init}")
        self.thresholds = dict(thresholds)
        self.lr = lr
        self.values: dict[str, float] = {k: float(init) for k in thresholds}

    def ascend(self, mean_violations: dict[str, float]) -> None:
        for k, d in mean_violations.items():
            self.values[k] = max(0.0, self.values[k] + self.lr * (d - self.thresholds[k]))

    def state_dict(self) -> dict[str, float]:
        return dict(self.values)

    def load_state_dict(self, state: dict[str, float]) -> None:
        self.values = {k: float(state[k]) for k in self.thresholds}
