"""n-step returns for A2C, with terminations and truncations inside the rollout."""

from __future__ import annotations

import torch


def nstep_returns(
    rewards: torch.Tensor,
    terminated: torch.Tensor,
    truncated: torch.Tensor,
    final_values: torch.Tensor,
    last_values: torch.Tensor,
    gamma: float,
) -> torch.Tensor:
    """Discounted n-step returns, shape (T, N), for a rollout of T steps of N envs.

    - after a termination the future is worth 0: ``R_t = r_t``;
    - after a truncation (a time limit) it is worth the value of the state the episode was cut in:
      ``R_t = r_t + gamma * V(final_obs_t)``, passed as ``final_values[t]``;
    - otherwise ``R_t = r_t + gamma * R_{t+1}``, with ``R_T = V(s_T)`` (``last_values``).
    """
    returns = torch.empty_like(rewards)
    future = last_values
    for t in reversed(range(rewards.shape[0])):
        future = torch.where(truncated[t], final_values[t], future)
        future = torch.where(terminated[t], torch.zeros_like(future), future)
        future = rewards[t] + gamma * future
        returns[t] = future
    return returns
