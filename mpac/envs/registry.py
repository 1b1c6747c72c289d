"""Build train and eval envs from an env config."""

from __future__ import annotations

from typing import Any

from mpac.envs.atari import GAMES, AtariVectorEnv
from mpac.envs.base import VectorEnv
from mpac.envs.classic import ClassicVectorEnv
from mpac.envs.pendulum import PendulumVectorEnv

ENV_KINDS = ("atari", "classic")


def _classic(env_cfg: Any, num_envs: int) -> VectorEnv:
    """Pendulum as arrays (bit-identical to, and ~3x faster than, the gymnasium envs in a loop)."""
    kind = PendulumVectorEnv if env_cfg.id == "Pendulum-v1" else ClassicVectorEnv
    return kind(env_cfg.id, num_envs, env_cfg.get("torque_bins"))


def make_train_env(env_cfg: Any, num_threads: int = 0) -> VectorEnv:
    if env_cfg.kind == "atari":
        return AtariVectorEnv(env_cfg.id, env_cfg.num_envs, training=True, num_threads=num_threads,
                              groups=env_cfg.get("env_groups", 1))  # fmt: skip
    return _classic(env_cfg, env_cfg.num_envs)


def make_eval_env(env_cfg: Any, num_episodes: int, num_threads: int = 0) -> VectorEnv:
    """A separate test env with one sub-env per evaluation episode, run side by side."""
    if env_cfg.kind == "atari":
        return AtariVectorEnv(env_cfg.id, num_episodes, training=False, num_threads=num_threads)
    return _classic(env_cfg, num_episodes)


__all__ = ["ENV_KINDS", "GAMES", "make_eval_env", "make_train_env"]
