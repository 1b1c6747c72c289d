"""Entropy preference (Section 4): stay close to the uniform policy.

``d = KL(pi(.|s) || Uniform(A)) = log|A| - H(pi(.|s))``.
"""

from __future__ import annotations

import math

import torch

from mpac.networks import PolicyOutput
from mpac.preferences.base import Preference
from mpac.rollout import Rollout


def kl_to_uniform(logits: torch.Tensor) -> torch.Tensor:
    log_probs = torch.log_softmax(logits, dim=-1)
    return (log_probs.exp() * log_probs).sum(-1) + math.log(logits.shape[-1])


class Entropy(Preference):
    name = "entropy"

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        return kl_to_uniform(out.logits)
