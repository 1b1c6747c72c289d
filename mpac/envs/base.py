"""The vector-env interface the training loop sees."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class EnvSpec:
    """What a policy needs to know about an environment."""

    env_id: str
    obs_shape: tuple[int, ...]
    obs_dtype: str
    n_actions: int


@dataclass
class StepResult:
    """One step of all sub-environments.

    ``reward`` is what the agent learns from (clipped on ALE training envs); ``terminated`` marks
    the end of an episode for bootstrapping (a life loss on ALE training envs); ``truncated`` a time
    limit. ``final_obs[i]`` is the last observation of sub-env ``i`` where it ended, else unused.
    ``episode_returns`` lists the unclipped returns of whole episodes that finished at this step.
    """

    obs: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    final_obs: np.ndarray
    episode_returns: list[float] = field(default_factory=list)
    episode_done: np.ndarray | None = None  # whole episode (game) over, per sub-env


class VectorEnv(Protocol):
    spec: EnvSpec
    num_envs: int

    def reset(self, seeds: list[int] | None = None) -> np.ndarray: ...

    def step(self, actions: np.ndarray) -> StepResult: ...

    def get_state(self) -> dict | None:
        """A snapshot to continue from exactly, or None where the env cannot give one. Arrays
        and plain types only (no objects), so that a checkpoint holding it loads with
        ``torch.load(weights_only=True)`` (:func:`mpac.runfiles.load_checkpoint`)."""
        ...

    def set_state(self, state: dict) -> None: ...

    def close(self) -> None: ...


# act(t, envs, their observations) -> their actions; record(t, envs, their step)
Act = Callable[[int, slice, np.ndarray], np.ndarray]
Record = Callable[[int, slice, StepResult], None]
EVERY_ENV = slice(None)


def run_steps(env: VectorEnv, obs: np.ndarray, steps: int, act: Act, record: Record) -> np.ndarray:
    """``steps`` steps of every env from observations ``obs``, acting and recording through the
    callbacks; returns the last observations. An env that overlaps acting with stepping (ALE's
    groups, :meth:`mpac.envs.atari.AtariVectorEnv.run_steps`) does it its own way."""
    own = getattr(env, "run_steps", None)
    if own is not None:
        return own(obs, steps, act, record)
    return steps_in_turn(env, obs, steps, act, record)


def steps_in_turn(env: VectorEnv, obs: np.ndarray, steps: int, act: Act,
                  record: Record) -> np.ndarray:  # fmt: skip
    """:func:`run_steps` one whole step at a time: act on all envs, then step them all."""
    for t in range(steps):
        step = env.step(act(t, EVERY_ENV, obs))
        record(t, EVERY_ENV, step)
        obs = step.obs
    return obs


def generator_from_state(state: dict) -> np.random.Generator:
    """A NumPy generator continuing from ``state`` (``generator.bit_generator.state``, a dict of
    plain types), of the bit generator it names (PCG64 for gymnasium's)."""
    bit_generator = getattr(np.random, state["bit_generator"])()
    bit_generator.state = state
    return np.random.Generator(bit_generator)
