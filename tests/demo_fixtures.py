"""Small demonstration data made on the spot, for the demonstration tests (nothing is committed).

The "expert" is a fixed policy: an ActorCritic with its seeded initial trunk and a random policy
head, centred and scaled on states spread over Pendulum's observation space so that its logits
differ by several units: it prefers a definite action in each state, and different actions in
different states (a 2x512 MLP can clone it). Training a real expert takes minutes; this takes none
and is the same for every test run.
"""

from __future__ import annotations

import math
from pathlib import Path

import torch

from mpac.demos import Demos, load_demos
from mpac.demos import main as demos_main
from mpac.networks import ActorCritic

PENDULUM = {"env": "pendulum", "env_id": "Pendulum-v1", "network": "mlp", "obs_shape": [3],
            "n_actions": 11}  # fmt: skip
SHARPNESS = 5.0  # std of each logit over states: the preferred action gets ~0.8 of the mass


def pendulum_states(n: int, generator: torch.Generator) -> torch.Tensor:
    """Observations (cos theta, sin theta, theta dot) spread uniformly over Pendulum's space."""
    theta = (torch.rand(n, generator=generator) * 2 - 1) * math.pi
    speed = (torch.rand(n, generator=generator) * 2 - 1) * 8.0
    return torch.stack([theta.cos(), theta.sin(), speed], dim=-1)


@torch.no_grad()
def fixed_policy(seed: int = 0, sharpness: float = SHARPNESS) -> ActorCritic:
    torch.manual_seed(seed)
    policy = ActorCritic(PENDULUM["network"], tuple(PENDULUM["obs_shape"]), PENDULUM["n_actions"])
    generator = torch.Generator().manual_seed(seed)
    features = policy.trunk(pendulum_states(4096, generator))
    weight = torch.randn(policy.policy_head.weight.shape, generator=generator)
    weight *= sharpness / (features @ weight.T).std(0).mean()
    policy.policy_head.weight.copy_(weight)
    policy.policy_head.bias.copy_(-(features @ weight.T).mean(0))
    return policy


def save_checkpoint(policy: ActorCritic, path: Path, seed: int = 0) -> Path:
    """A checkpoint in the format mpac.train writes (the keys mpac.demos reads)."""
    torch.save({"meta": {**PENDULUM, "seed": seed}, "policy": policy.state_dict()}, path)
    return path


def write_demos(tmp_path: Path, transitions: int, *, policy: Path | None = None,
                seed: int = 0, name: str = "demos.npz") -> Path:  # fmt: skip
    """Record ``transitions`` steps of the fixed expert (or ``policy``) through mpac.demos."""
    if policy is None:
        policy = save_checkpoint(fixed_policy(), tmp_path / "expert.pt")
    out = tmp_path / name
    rc = demos_main([f"policy={policy}", "env=pendulum", f"seed={seed}",
                     f"transitions={transitions}", f"out={out}"])  # fmt: skip
    assert rc == 0
    return out


def expert_demos(tmp_path: Path, transitions: int) -> Demos:
    return load_demos(write_demos(tmp_path, transitions))
