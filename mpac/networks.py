"""The paper's two networks: the Nature CNN for ALE and a 2x512 ReLU MLP for classic control.

Orthogonal initialisation as in OpenAI baselines / Stable-Baselines3: gain sqrt(2) in the trunk,
0.01 for the policy head, 1 for the value head (it matters for A2C's learning speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

FEATURES = 512


def orthogonal_init(module: nn.Module, gain: float) -> nn.Module:
    for layer in module.modules():
        if isinstance(layer, nn.Linear | nn.Conv2d):
            nn.init.orthogonal_(layer.weight, gain)
            nn.init.zeros_(layer.bias)
    return module


class NatureCNN(nn.Module):
    """conv 32x8 s4, 64x4 s2, 64x3 s1, fc 512 (Mnih et al. 2015), on uint8 frames in [0, 255]."""

    def __init__(self, in_channels: int = 4):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(in_channels, 32, 8, stride=4), nn.ReLU(),
            nn.Conv2d(32, 64, 4, stride=2), nn.ReLU(),
            nn.Conv2d(64, 64, 3, stride=1), nn.ReLU(),
            nn.Flatten(),
            nn.Linear(64 * 7 * 7, FEATURES), nn.ReLU(),
        )  # fmt: skip
        orthogonal_init(self, math.sqrt(2))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.float()
        # in place where .float() made a copy: one 4-frame batch less to allocate and fill
        return self.net(x / 255.0 if x is obs else x.div_(255.0))


class MLP(nn.Module):
    """Two hidden layers of 512 ReLU units."""

    def __init__(self, obs_dim: int, dropout: float = 0.0):
        super().__init__()
        self.net = nn.Sequential(
            nn.Linear(obs_dim, FEATURES), nn.ReLU(), nn.Dropout(dropout),
            nn.Linear(FEATURES, FEATURES), nn.ReLU(), nn.Dropout(dropout),
        )  # fmt: skip
        orthogonal_init(self, math.sqrt(2))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs.float())


def make_trunk(network: str, obs_shape: tuple[int, ...], dropout: float = 0.0) -> nn.Module:
    if network == "cnn":
        return NatureCNN(obs_shape[0])
    if network == "mlp":
        return MLP(int(math.prod(obs_shape)), dropout)
    raise ValueError(f"unknown network {network!r}; known: cnn, mlp")


@dataclass
class PolicyOutput:
    """What one forward pass gives: action logits, state values, the actor's features (the
    shared trunk's) and the critic's (the same tensor where the trunk is shared)."""

    logits: torch.Tensor
    value: torch.Tensor
    features: torch.Tensor
    value_features: torch.Tensor | None = None  # None: the shared features

    def __post_init__(self) -> None:
        if self.value_features is None:
            self.value_features = self.features

    @property
    def dist(self) -> torch.distributions.Categorical:
        # no argument validation: the logits come from the network and the actions from it
        return torch.distributions.Categorical(logits=self.logits, validate_args=False)


class ActorCritic(nn.Module):
    """A policy head and a value head on one shared trunk (``shared=True``, the default), or
    on two trunks of the same architecture (``shared=False``, ``env.shared_trunk=false``), as
    Stable-Baselines3 builds actor and critic by default: then the value loss shapes only the
    critic's trunk, and ``trunk`` is the actor's."""

    def __init__(self, network: str, obs_shape: tuple[int, ...], n_actions: int,
                 shared: bool = True):  # fmt: skip
        super().__init__()
        self.trunk = make_trunk(network, obs_shape)
        self.policy_head = orthogonal_init(nn.Linear(FEATURES, n_actions), 0.01)
        self.value_head = orthogonal_init(nn.Linear(FEATURES, 1), 1.0)
        # made last, so that a shared network draws its initial weights as before
        self.value_trunk = None if shared else make_trunk(network, obs_shape)

    def value_features(self, obs: torch.Tensor) -> torch.Tensor:
        """The critic's features: what V (and GAIL's V_gail) is a linear head on."""
        return self.trunk(obs) if self.value_trunk is None else self.value_trunk(obs)

    def forward(self, obs: torch.Tensor) -> PolicyOutput:
        features = self.trunk(obs)
        value_features = features if self.value_trunk is None else self.value_trunk(obs)
        return PolicyOutput(
            self.policy_head(features), self.value_head(value_features).squeeze(-1), features,
            value_features,
        )  # fmt: skip

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        return self.policy_head(self.trunk(obs))
