"""The losses: A2C's, and M-PAC's saddle point on top of it (Section 3, last equation).

    min_theta max_lambda  E_pi[ -A(s, a) + sum_k lambda_k (d_k(pi, s, a) - l_k) ]

theta descends the Lagrangian with every lambda_k held constant; each lambda_k ascends it by
projected plain SGD, ``lambda_k <- max(0, lambda_k + lr * (mean d_k - l_k))``
(:class:`LagrangeMultipliers`). ``algo.multiplier=pid`` sets each lambda_k by a PID controller
on the violation instead (:class:`PIDLagrangeMultipliers`): a reading of ours, not the paper's.
"""

from __future__ import annotations

import math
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

    def columns(self, k: str) -> dict[str, float]:
        """Metrics columns beside ``lambda/<k>``: none, lambda is the whole state."""
        return {}

    def state_dict(self) -> dict[str, float]:
        return dict(self.values)

    def load_state_dict(self, state: dict[str, float]) -> None:
        self.values = {k: float(state[k]) for k in self.thresholds}


class PIDLagrangeMultipliers:
    """One lambda_k >= 0 per preference, set by a PID controller on the constraint's error
    (Stooke, Achiam and Abbeel 2020, Algorithm 2), with the error smoothed for P and D:

        e_k = mean d_k - setpoint * l_k
        I_k <- max(0, I_k + ki * e_k)                      the paper's SGD update, ki its lr
        s_k <- ema * s_k + (1 - ema) * e_k                 the smoothed error (s_k = 0 at first)
        lambda_k = max(0, kp * s_k + I_k + kd * max(0, s_k - s_k_before))

    The integral is projected at 0 (it cannot store up slack while a constraint is met) and
    the derivative counts only rises, so D raises lambda ahead of a growing violation but never
    lowers it. ``setpoint`` aims the controller below the threshold (at ``setpoint * l_k``), so
    that a held constraint's noise stays under the threshold. ``lambda_max`` caps a named
    preference's lambda and integral (clamping anti-windup, for a constraint no weight meets);
    there is none by default, as the paper's lambda has none. With ``kp = kd = 0`` and
    ``setpoint = 1`` this is :class:`LagrangeMultipliers`, bit for bit; P and D add a response
    to the violation now and to its rise, so lambda need not wait for the integral to build
    up, nor to unwind an overshoot."""

    def __init__(self, thresholds: dict[str, float], kp: float, ki: float, kd: float,
                 ema: float, setpoint: float = 1.0, init: float = 0.0,
                 lambda_max: dict[str, float] | None = None):  # fmt: skip
        if min(kp, ki, kd, init) < 0:
            raise ValueError(f"PID gains and lambda init must be >= 0, got kp={kp}, ki={ki}, "
                             f"kd={kd}, init={init}")  # fmt: skip
        if not 0 <= ema < 1:
            raise ValueError(f"PID ema must be in [0, 1), got {ema}")
        if not 0 < setpoint <= 1:
            raise ValueError(f"PID setpoint must be in (0, 1], got {setpoint}")
        caps = dict(lambda_max or {})
        if unknown := sorted(set(caps) - set(thresholds)):
            raise ValueError(f"PID lambda_max names {', '.join(unknown)}, not among the "
                             f"preferences {', '.join(thresholds)}")  # fmt: skip
        if not all(cap > 0 for cap in caps.values()):
            raise ValueError(f"PID lambda_max must be > 0, got {caps}")
        self.thresholds = dict(thresholds)
        self.kp, self.ki, self.kd, self.ema, self.setpoint = kp, ki, kd, ema, setpoint
        self.lambda_max = {k: float(caps.get(k, math.inf)) for k in thresholds}
        self.integral: dict[str, float] = {k: float(init) for k in thresholds}
        self.smoothed_error: dict[str, float] = {k: 0.0 for k in thresholds}
        self.rise: dict[str, float] = {k: 0.0 for k in thresholds}  # the last update's
        self.values: dict[str, float] = {k: float(init) for k in thresholds}

    def ascend(self, mean_violations: dict[str, float]) -> None:
        for k, d in mean_violations.items():
            error = d - self.setpoint * self.thresholds[k]
            # clamped at the cap too, so the integral does not wind up beyond what lambda can be
            self.integral[k] = min(max(0.0, self.integral[k] + self.ki * error),
                                   self.lambda_max[k])
            smoothed = self.ema * self.smoothed_error[k] + (1 - self.ema) * error
            self.rise[k] = max(0.0, smoothed - self.smoothed_error[k])
            self.smoothed_error[k] = smoothed
            pid = self.kp * smoothed + self.integral[k] + self.kd * self.rise[k]
            self.values[k] = min(max(0.0, pid), self.lambda_max[k])

    def columns(self, k: str) -> dict[str, float]:
        """lambda_k's three terms after the last update (lambda_k = max(0, their sum), at most
        its ``lambda_max``)."""
        return {f"pid_p/{k}": self.kp * self.smoothed_error[k], f"pid_i/{k}": self.integral[k],
                f"pid_d/{k}": self.kd * self.rise[k]}  # fmt: skip

    def state_dict(self) -> dict[str, dict[str, float]]:
        return {"values": dict(self.values), "integral": dict(self.integral),
                "smoothed_error": dict(self.smoothed_error), "rise": dict(self.rise)}  # fmt: skip

    def load_state_dict(self, state: dict[str, dict[str, float]]) -> None:
        for name in ("values", "integral", "smoothed_error", "rise"):
            setattr(self, name, {k: float(state[name][k]) for k in self.thresholds})


# what the trainer holds, as algo.multiplier picks
Multipliers = LagrangeMultipliers | PIDLagrangeMultipliers
