"""Build train and eval envs from an env config."""

from __future__ import annotations

from typing import Any

from mpac.envs.atari import GAMES, AtariVectorEnv
from mpac.envs.base import VectorEnv
from mpac.envs.classic import ClassicVectorEnv

ENV_KINDS = ("atari", "classic")


def make_train_env(env_cfg: Any, num_threads: int = 0) -> VectorEnv:
    if env_cfg.kind == "atari":
        return AtariVectorEnv(env_cfg.id, env_cfg.num_envs, training=True, num_threads=num_threads)
    return ClassicVectorEnv(env_cfg.id, env_cfg.num_envs, env_cfg.get("torque_bins"))


def make_eval_env(env_cfg: Any, num_episodes: int, num_threads: int = 0) -> VectorEnv:
    """A separate test env with one sub-env per evaluation episode, run side by side."""
    if env_cfg.kind == "atari":
        return AtariVectorEnv(env_cfg.id, num_episodes, training=False, num_threads=num_threads)
    return ClassicVectorEnv(env_cfg.id, num_episodes, env_cfg.get("torque_bins"))


__all__ = ["ENV_KINDS", "GAMES", "make_eval_env", "make_train_env"]
