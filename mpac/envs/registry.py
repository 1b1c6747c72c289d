"""Build train and eval envs from an env config.

Each env family lives in its own module, imported only when a run asks for one of its envs
(:func:`family_module`): a Pendulum run never imports ale-py, so the identity of a run
(:mod:`mpac.identity`) covers the family it runs and no other.
"""

from __future__ import annotations

import importlib
from typing import Any

from mpac.envs.base import VectorEnv

ENV_KINDS = ("atari", "classic")
# the vector env class of each family module
FAMILY_CLASSES = {
    "mpac.envs.atari": "AtariVectorEnv",
    # Pendulum as arrays: bit-identical to gymnasium's, ~3x faster
    "mpac.envs.pendulum": "PendulumVectorEnv",
    "mpac.envs.classic": "ClassicVectorEnv",
}


def family_module(kind: str, env_id: str) -> str:
    """The module that steps an env of this ``kind`` and gymnasium ``env_id``."""
    if kind == "atari":
        return "mpac.envs.atari"
    return "mpac.envs.pendulum" if env_id == "Pendulum-v1" else "mpac.envs.classic"


def _family(env_cfg: Any) -> type:
    module = family_module(env_cfg.kind, env_cfg.id)
    return getattr(importlib.import_module(module), FAMILY_CLASSES[module])


def make_train_env(env_cfg: Any, num_threads: int = 0) -> VectorEnv:
    if env_cfg.kind == "atari":
        groups = env_cfg.get("env_groups", 1)
        return _family(env_cfg)(
            env_cfg.id, env_cfg.num_envs, training=True, num_threads=num_threads, groups=groups
        )
    return _family(env_cfg)(env_cfg.id, env_cfg.num_envs, env_cfg.get("torque_bins"))


def make_eval_env(env_cfg: Any, num_episodes: int, num_threads: int = 0) -> VectorEnv:
    """A separate test env with one sub-env per evaluation episode, run side by side."""
    if env_cfg.kind == "atari":
        return _family(env_cfg)(env_cfg.id, num_episodes, training=False, num_threads=num_threads)
    return _family(env_cfg)(env_cfg.id, num_episodes, env_cfg.get("torque_bins"))


__all__ = ["ENV_KINDS", "family_module", "make_eval_env", "make_train_env"]
