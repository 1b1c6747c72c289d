"""Evaluation on a separate test env: whole episodes, unclipped reward, side by side."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from mpac.envs import VectorEnv
from mpac.networks import ActorCritic


@dataclass
class EvalResult:
    returns: np.ndarray  # one per episode
    unfinished: int  # episodes cut by the step cap; they score their partial return

    @property
    def mean(self) -> float:
        return float(self.returns.mean())

    @property
    def std(self) -> float:
        return float(self.returns.std())


@torch.no_grad()
def evaluate(
    policy: ActorCritic,
    env: VectorEnv,
    device: torch.device,
    max_steps: int,
    greedy: bool = False,
    seeds: list[int] | None = None,
    generator: torch.Generator | None = None,
) -> EvalResult:
    """Play one episode in each sub-env of ``env`` (at most ``max_steps`` steps each).

    ``seeds`` seeds the env's first reset; later calls pass None and continue its random stream.
    Actions are sampled with ``generator`` so that evaluating leaves the training RNG untouched.
    """
    was_training = policy.training
    policy.eval()
    obs = env.reset(seeds)
    n = env.num_envs
    returns = np.zeros(n, dtype=np.float64)
    done = np.zeros(n, dtype=bool)
    for _ in range(max_steps):
        logits = policy.logits(torch.as_tensor(obs, device=device)).float()
        if greedy:
            actions = logits.argmax(-1)
        else:
            actions = torch.multinomial(logits.softmax(-1).cpu(), 1, generator=generator)[:, 0]
        step = env.step(actions.cpu().numpy())
        returns += np.where(done, 0.0, step.reward)
        done |= step.episode_done
        if done.all():
            break
        obs = step.obs
    policy.train(was_training)
    return EvalResult(returns, int((~done).sum()))
