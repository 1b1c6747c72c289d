"""Environments of the paper, behind one small interface.

``make_train_env`` and ``make_eval_env`` return a :class:`VectorEnv` whose ``step`` gives numpy
arrays and, for every sub-environment that ended an episode, the observation it ended on
(``final_obs``) so that truncated episodes can be bootstrapped. Episode returns reported by the
training env are whole-episode returns of the *unclipped* reward (whole games on ALE).
"""

from mpac.envs.base import EnvSpec, StepResult, VectorEnv, run_steps
from mpac.envs.registry import ENV_KINDS, make_eval_env, make_train_env

__all__ = [
    "ENV_KINDS",
    "EnvSpec",
    "StepResult",
    "VectorEnv",
    "make_eval_env",
    "make_train_env",
    "run_steps",
]
