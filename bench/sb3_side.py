"""Stable-Baselines3 A2C on exactly our envs and network, for a side-by-side throughput benchmark.

- :class:`OurVecEnv` wraps one of our vector envs (:mod:`mpac.envs`) as an SB3 ``VecEnv``, so both
  sides step the same emulators with the same preprocessing (ALE: ``ale_py.AtariVectorEnv``'s
  native DeepMind pipeline, life loss as termination, reward clipped to its sign);
- the network is the same: the Nature CNN (SB3's ``NatureCNN``, heads straight on its 512
  features) or a shared 2x512 ReLU MLP (:class:`SharedMLP`), orthogonal initialisation as ours;
- the optimiser is Adam with our lr and eps (not SB3's default RMSprop), n_steps 5, gamma 0.99,
  n-step returns (``gae_lambda=1``), our entropy and value coefficients and gradient clip.

Stable-Baselines3 is a benchmark-only dependency (``pip install -e .[bench]``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import A2C
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvStepReturn
from torch import nn

from mpac.envs.base import VectorEnv
from mpac.networks import FEATURES


class OurVecEnv(VecEnv):
    """One of our :class:`mpac.envs.VectorEnv` as an SB3 ``VecEnv`` (autoreset, terminal obs)."""

    def __init__(self, env: VectorEnv, seed: int = 0):
        spec = env.spec
        if spec.obs_dtype == "uint8":
            space = gym.spaces.Box(0, 255, spec.obs_shape, np.uint8)
        else:
            space = gym.spaces.Box(-np.inf, np.inf, spec.obs_shape, np.float32)
        super().__init__(env.num_envs, space, gym.spaces.Discrete(spec.n_actions))
        self.env = env
        self.seeds = [seed * 1000 + i for i in range(env.num_envs)]
        self._actions = np.zeros(env.num_envs, dtype=np.int64)

    def reset(self) -> np.ndarray:
        return self.env.reset(seeds=self.seeds)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        step = self.env.step(self._actions)
        dones = step.terminated | step.truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = step.final_obs[i]
            infos[i]["TimeLimit.truncated"] = bool(step.truncated[i] and not step.terminated[i])
        return step.obs, step.reward, dones, infos

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [None] * self.num_envs

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        pass

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kw: Any) -> list:
        return [None] * self.num_envs

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * self.num_envs


class SharedMLP(BaseFeaturesExtractor):
    """Our classic-control trunk for SB3: two shared hidden layers of 512 ReLU units."""

    def __init__(self, observation_space: gym.spaces.Box):
        super().__init__(observation_space, FEATURES)
        obs_dim = int(np.prod(observation_space.shape))
        self.net = nn.Sequential(
            nn.Linear(obs_dim, FEATURES), nn.ReLU(), nn.Linear(FEATURES, FEATURES), nn.ReLU()
        )

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs.flatten(1).float())


def make_sb3_a2c(cfg: Any, env: VectorEnv) -> A2C:
    """SB3 A2C with our config's settings (``cfg`` a composed :mod:`mpac.config` config)."""
    algo = cfg.algo
    policy_kwargs: dict[str, Any] = {
        "optimizer_class": torch.optim.Adam,
        "optimizer_kwargs": {"eps": algo.adam_eps},
        "net_arch": [],
    }
    if cfg.env.network == "cnn":
        policy = "CnnPolicy"
    else:
        policy = "MlpPolicy"
        policy_kwargs["features_extractor_class"] = SharedMLP
    return A2C(
        policy, OurVecEnv(env, cfg.seed), learning_rate=algo.lr, n_steps=algo.n_steps,
        gamma=algo.gamma, gae_lambda=1.0, ent_coef=algo.entropy_coef, vf_coef=algo.value_coef,
        max_grad_norm=algo.max_grad_norm, normalize_advantage=False, policy_kwargs=policy_kwargs,
        device="cpu", seed=cfg.seed, verbose=0,
    )  # fmt: skip
