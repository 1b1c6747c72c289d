"""A rollout of T steps of N envs, kept in its (T, N) layout."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class Rollout:
    """One batch of on-policy experience.

    ``final_obs[t, i]`` is the observation an episode of env ``i`` ended on at step ``t`` (where
    ``terminated | truncated``), ``final_values`` its value under the policy that collected the
    batch (used to bootstrap truncations), and ``last_obs`` the state s_T the rollout stops in.
    """

    obs: torch.Tensor  # (T, N, *obs_shape)
    actions: torch.Tensor  # (T, N) int64
    rewards: torch.Tensor  # (T, N)
    terminated: torch.Tensor  # (T, N) bool
    truncated: torch.Tensor  # (T, N) bool
    final_obs: torch.Tensor  # (T, N, *obs_shape)
    final_values: torch.Tensor  # (T, N)
    last_obs: torch.Tensor  # (N, *obs_shape)

    @property
    def num_steps(self) -> int:
        return self.actions.shape[0]

    @property
    def num_envs(self) -> int:
        return self.actions.shape[1]

    @property
    def flat_obs(self) -> torch.Tensor:
        return self.obs.flatten(0, 1)

    @property
    def flat_actions(self) -> torch.Tensor:
        return self.actions.flatten()
