"""Stable-Baselines3's A2C as a peer of our A2C: ``python -m mpac.train algo=sb3_a2c env=...``.

The peer trains ``stable_baselines3.A2C`` with every setting of our ``algo=a2c``
(``mpac/conf/algo/sb3_a2c.yaml`` is ``a2c.yaml`` renamed) and writes the run files our trainer
writes (``config.yaml``, ``metrics.csv`` with the same columns, ``summary.json`` with the same
keys, ``policy.pt`` in our format), so a sweep can set it beside ``a2c`` with nothing else
changed. :class:`SB3A2C` is a :class:`mpac.learner.Learner`, so our run driver
(:func:`mpac.run.run`) trains, checkpoints and publishes it as it does our trainer, and it is
evaluated by *our* code: :meth:`mpac.learner.Learner.evaluate` (the same separate test env,
episodes, step cap, seeds and action sampling: a sample from the policy with the evaluation's
own generator, or the argmax with ``eval.greedy=true``), at env step 0 and after every epoch of
``steps_per_epoch x num_envs`` env steps; the metrics row is
:meth:`mpac.learner.Learner.metrics_row`, the one our trainer's rows come from.

How each setting maps (ours -> SB3):

- envs: :func:`mpac.envs.make_train_env` wrapped as an SB3 ``VecEnv`` (:class:`OurVecEnv`), so
  both step the same emulators with the same preprocessing (ALE: ``ale_py.AtariVectorEnv``'s
  DeepMind pipeline, life loss as termination, reward clipped to its sign; Pendulum: 11 torques),
  ``env.num_envs`` of them (SB3's ``n_envs``), reset with our ``train_envs`` seeds
  (:mod:`mpac.seeding`);
- ``algo.reward_scale`` (Pendulum: 0.1): :class:`OurVecEnv` hands SB3 ``reward * reward_scale``;
  training returns (``train_return_mean``) stay our env's unscaled, unclipped episode returns;
- truncation (a time limit): ours bootstraps ``r + gamma V(final_obs)``; SB3 does the same from
  the ``terminal_observation`` and ``TimeLimit.truncated`` infos :class:`OurVecEnv` gives;
- network: ``CnnPolicy`` (SB3's ``NatureCNN``: the same layers as ours, frames / 255 by
  ``normalize_images``) or ``MlpPolicy`` with :class:`SharedMLP` (our 2x512 ReLU trunk), both
  with ``net_arch=[]`` and ``share_features_extractor=True``: one shared trunk, the policy and
  value heads straight on its 512 features, as :class:`mpac.networks.ActorCritic`
  (``env.shared_trunk=false`` -> ``share_features_extractor=False``: two trunks, as ours then);
- initialisation: ``ortho_init=True``, SB3's orthogonal init with our gains (sqrt 2 trunk, 0.01
  policy head, 1 value head, zero biases);
- optimiser: ``torch.optim.Adam`` (``optimizer_class``; not SB3's default RMSprop) with
  ``learning_rate=algo.lr`` (constant) and ``eps=algo.adam_eps``, default betas, as our
  trainer (torch's fused Adam);
- ``algo.n_steps`` -> ``n_steps``; ``algo.gamma`` -> ``gamma``; our n-step returns ->
  ``gae_lambda=1.0`` (GAE(1) is the n-step return bootstrapped from the last state's value);
  advantages not normalised (``normalize_advantage=False``, ours neither);
- loss: ``algo.entropy_coef`` -> ``ent_coef``, ``algo.value_coef`` -> ``vf_coef`` (both
  ``mean (R - V)^2``), ``algo.max_grad_norm`` -> ``max_grad_norm`` (over all parameters);
- budget: one ``learn(steps_per_epoch * num_envs)`` per epoch, continuing
  (``reset_num_timesteps=False``), i.e. ``steps_per_epoch / n_steps`` updates per epoch as ours;
- ``seed`` -> SB3's ``seed`` (Python, NumPy and torch seeded); ``device``; ``threads`` ->
  ``torch.set_num_threads``, as ours; ``loss/*`` columns: the epoch's mean of SB3's per-update
  losses (``loss/entropy`` the mean entropy, i.e. minus SB3's ``entropy_loss``).

Not the same: the random streams (SB3 initialises the layers in another order and samples
actions through ``Categorical.sample``), so one seed gives a different, statistically equivalent
run, not ours bit for bit; a non-finite loss is caught after SB3's update, not before it (our
trainer also checks the gradient norm, which SB3 does not expose). A killed peer run resumes
from its last epoch's checkpoint (SB3's policy and Adam state, its counters, last observations
and episode starts, our envs' state and the RNG states): exactly where the envs can be
snapshotted (classic control), else, as ours on ALE, a statistically equivalent continuation
with the training envs re-seeded by epoch. ``precision=bf16`` is refused (:mod:`mpac.config`):
SB3 has no autocast.

Stable-Baselines3 is an optional dependency (``pip install -e '.[bench]'``); ``bench/sb3_side.py``
(the throughput benchmark's SB3 side) imports from here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from importlib import metadata
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from omegaconf import DictConfig
from stable_baselines3 import A2C
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.policies import ActorCriticPolicy, BaseModel
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvStepReturn
from torch import nn

from mpac.envs import make_eval_env, make_train_env
from mpac.envs.base import VectorEnv
from mpac.learner import (
    EpochStats,
    Learner,
    NonFiniteError,
    load_rng_states,
    pick_device,
    rng_states,
)
from mpac.networks import FEATURES, ActorCritic
from mpac.runio import library_versions
from mpac.seeding import RunSeeds


class OurVecEnv(VecEnv):
    """One of our :class:`mpac.envs.VectorEnv` as an SB3 ``VecEnv`` (autoreset, terminal obs).

    The reward handed to SB3 is ``reward * reward_scale``; the unscaled returns of the episodes
    that end are appended to ``episode_returns``."""

    def __init__(self, env: VectorEnv, seed: int = 0, reward_scale: float = 1.0):
        spec = env.spec
        if spec.obs_dtype == "uint8":
            space = gym.spaces.Box(0, 255, spec.obs_shape, np.uint8)
        else:
            space = gym.spaces.Box(-np.inf, np.inf, spec.obs_shape, np.float32)
        super().__init__(env.num_envs, space, gym.spaces.Discrete(spec.n_actions))
        self.env = env
        self.seeds = RunSeeds(seed).many("train_envs", env.num_envs)
        self.reward_scale = float(reward_scale)
        self.episode_returns: list[float] = []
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
        self.episode_returns.extend(step.episode_returns)
        reward = step.reward if self.reward_scale == 1.0 else step.reward * self.reward_scale
        return step.obs, reward, dones, infos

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


def make_sb3_a2c(
    cfg: Any, env: VectorEnv, device: str | torch.device = "cpu", cls: type[A2C] = A2C
) -> A2C:
    """SB3 A2C (or ``cls``) with our config's settings (``cfg`` a composed :mod:`mpac.config`
    config) on ``env``, one of our training envs."""
    algo = cfg.algo
    policy_kwargs: dict[str, Any] = {
        "optimizer_class": torch.optim.Adam,
        "optimizer_kwargs": {"eps": algo.adam_eps},
        "net_arch": [],
        # env.shared_trunk=false: separate actor and critic extractors, SB3's own default
        "share_features_extractor": bool(cfg.env.shared_trunk),
        "ortho_init": True,
        "normalize_images": True,
    }
    if cfg.env.network == "cnn":
        policy = "CnnPolicy"
    else:
        policy = "MlpPolicy"
        policy_kwargs["features_extractor_class"] = SharedMLP
    model = cls(
        policy, OurVecEnv(env, cfg.seed, algo.reward_scale), learning_rate=algo.lr,
        n_steps=algo.n_steps, gamma=algo.gamma, gae_lambda=1.0, ent_coef=algo.entropy_coef,
        vf_coef=algo.value_coef, max_grad_norm=algo.max_grad_norm, use_rms_prop=False,
        normalize_advantage=False, policy_kwargs=policy_kwargs, device=str(device),
        seed=RunSeeds(cfg.seed).one("sb3"), verbose=0,
    )  # fmt: skip
    # a logger that writes nothing (else every learn() call makes a /tmp/SB3-<time> folder)
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


class EvalPolicy(nn.Module):
    """SB3's policy as our evaluation sees a policy: ``logits(obs)``, by SB3's own forward path
    (its preprocessing, features extractor and action net)."""

    def __init__(self, policy: ActorCriticPolicy):
        super().__init__()
        self.policy = policy

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        p = self.policy
        # BaseModel's: ActorCriticPolicy's own gives both features where they are not shared
        features = BaseModel.extract_features(p, obs, p.pi_features_extractor)
        return p.action_net(p.mlp_extractor.forward_actor(features))


def _layers(module: nn.Module) -> list[nn.Module]:
    return [m for m in module.modules() if isinstance(m, nn.Linear | nn.Conv2d)]


def to_actor_critic(
    policy: ActorCriticPolicy, network: str, obs_shape: tuple[int, ...], n_actions: int
) -> ActorCritic:
    """Our :class:`ActorCritic` holding the SB3 policy's weights (they are the same layers)."""
    if list(policy.mlp_extractor.parameters()):
        raise ValueError("the SB3 policy has hidden layers after its trunk (net_arch != [])")
    shared = policy.share_features_extractor
    ours = ActorCritic(network, obs_shape, n_actions, shared=shared)
    source = [*_layers(policy.pi_features_extractor), policy.action_net, policy.value_net]
    target = [*_layers(ours.trunk), ours.policy_head, ours.value_head]
    if not shared:
        source += _layers(policy.vf_features_extractor)
        target += _layers(ours.value_trunk)
    if len(source) != len(target):
        raise ValueError(f"SB3 has {len(source)} layers, ours {len(target)}")
    with torch.no_grad():
        for theirs, mine in zip(source, target, strict=True):
            if theirs.weight.shape != mine.weight.shape:
                raise ValueError(f"layer shapes differ: {theirs} vs {mine}")
            mine.weight.copy_(theirs.weight)
            mine.bias.copy_(theirs.bias)
    return ours


class TrackedA2C(A2C):
    """SB3's A2C that adds each update's losses to ``stats`` (SB3's logger keeps the last only)
    and stops on a non-finite one, as our trainer does."""

    stats: EpochStats | None = None

    def train(self) -> None:
        super().train()
        logged = self.logger.name_to_value
        losses = {"policy": logged["train/policy_loss"], "value": logged["train/value_loss"],
                  "entropy": -logged["train/entropy_loss"]}  # fmt: skip
        for name, value in losses.items():
            if not math.isfinite(value):
                label = name if name == "entropy" else f"{name} loss"
                raise NonFiniteError(
                    f"non-finite {label} at update {self._n_updates} (env step "
                    f"{self.num_timesteps})"
                )
        if self.stats is not None:
            self.stats.updates += 1
            for name, value in losses.items():
                self.stats.add(name, value, self.stats.loss_sums)


class SB3A2C(Learner):
    """SB3's A2C as a :class:`mpac.learner.Learner`: trained by SB3, evaluated, logged,
    checkpointed and published by our code."""

    def __init__(self, cfg: DictConfig):
        self.cfg = cfg
        self.device = pick_device(cfg.device)
        torch.set_num_threads(cfg.threads)
        self.seeds = RunSeeds(cfg.seed)
        self.seeds.seed_globals()
        env = make_train_env(cfg.env, num_threads=cfg.threads)
        self.eval_env = make_eval_env(cfg.env, cfg.budget.eval_episodes, num_threads=cfg.threads)
        self.spec = env.spec
        self.model = make_sb3_a2c(cfg, env, self.device, cls=TrackedA2C)
        self.venv = self.model.get_env()
        assert isinstance(self.venv, OurVecEnv)  # SB3 adds no wrapper to channels-first frames
        self.policy = EvalPolicy(self.model.policy)
        self.eval_generator = self.seeds.generator("eval_actions")
        self.eval_seeded = False

    @property
    def env_steps(self) -> int:
        return self.model.num_timesteps

    @property
    def updates(self) -> int:
        return self.model._n_updates

    def train_epoch(self, stats: EpochStats, advance: Callable[[int], None]) -> None:
        """``steps_per_epoch`` steps of every env: ``steps_per_epoch / n_steps`` updates."""
        self.model.stats = stats
        self.venv.episode_returns = stats.train_returns
        steps = self.cfg.budget.steps_per_epoch * self.cfg.env.num_envs
        self.model.learn(steps, reset_num_timesteps=False, log_interval=None)
        advance(steps)

    def state_dict(self) -> dict:
        """What SB3's next ``learn`` reads (policy, Adam, counters, last observations and
        episode starts), our envs' state (None where they cannot be snapshotted) and the RNGs."""
        model = self.model
        return {
            "policy": model.policy.state_dict(),
            "optimizer": model.policy.optimizer.state_dict(),
            "num_timesteps": model.num_timesteps,
            "n_updates": model._n_updates,
            "last_obs": model._last_obs,
            "last_episode_starts": model._last_episode_starts,
            "eval_seeded": self.eval_seeded,
            "rng": rng_states(self.eval_generator),
            "env_state": self.venv.env.get_state(),
            "eval_env_state": self.eval_env.get_state(),
        }

    def load_state_dict(self, state: dict, epoch: int) -> bool:
        """Continue from ``state``, as :meth:`mpac.trainer.Trainer.load_state_dict` does: the
        envs restored exactly where they can be, else re-seeded with seeds of the epoch."""
        model = self.model
        model.policy.load_state_dict(state["policy"])
        model.policy.optimizer.load_state_dict(state["optimizer"])
        model.num_timesteps, model._n_updates = state["num_timesteps"], state["n_updates"]
        load_rng_states(state["rng"], self.eval_generator)
        exact = state["env_state"] is not None and state["eval_env_state"] is not None
        if exact:
            self.venv.env.set_state(state["env_state"])
            self.eval_env.set_state(state["eval_env_state"])
            model._last_obs = state["last_obs"]
            model._last_episode_starts = state["last_episode_starts"]
            self.eval_seeded = state["eval_seeded"]
        else:  # SB3's next learn() resets the envs, with these seeds
            n = self.cfg.env.num_envs
            self.venv.seeds = self.seeds.many("resume_train_envs", n, start=epoch * n)
            model._last_obs = None
            self.eval_seeded = False
        return exact

    def final_policy(self) -> dict:
        """``policy.pt`` as our trainer writes it: loadable by :func:`mpac.demos.load_policy`."""
        spec = self.spec
        policy = to_actor_critic(self.model.policy, self.cfg.env.network, spec.obs_shape,
                                 spec.n_actions)  # fmt: skip
        meta = {"env": self.cfg.env.name, "env_id": spec.env_id, "network": self.cfg.env.network,
                "obs_shape": list(spec.obs_shape), "n_actions": spec.n_actions,
                "shared_trunk": self.cfg.env.shared_trunk, "seed": self.cfg.seed,
                "peer": "stable-baselines3 A2C"}  # fmt: skip
        return {"meta": meta, "policy": policy.state_dict(), "preferences": {}, "multipliers": {}}

    def versions(self) -> dict[str, str]:
        return {**library_versions(), "stable-baselines3": metadata.version("stable-baselines3")}
