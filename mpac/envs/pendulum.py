"""Pendulum-v1 with a discretised torque, all sub-envs stepped at once in NumPy.

The same numbers as :class:`mpac.envs.classic.ClassicVectorEnv` on ``Pendulum-v1`` (gymnasium's
``PendulumEnv`` behind its wrappers, our :class:`~mpac.envs.classic.DiscretePendulum`, a
200-step time limit), bit for bit: the same float64/float32 operations in the same order, one
NumPy generator per sub-env seeded as gymnasium seeds it, drawn from only at that sub-env's
resets. Stepping 8 envs costs one set of array operations instead of 8 passes through four
wrappers (about 30 us each).
"""

from __future__ import annotations

import numpy as np
from gymnasium.envs.classic_control.pendulum import DEFAULT_X, DEFAULT_Y
from gymnasium.utils import seeding

from mpac.envs.base import EnvSpec, StepResult, generator_from_state

# gymnasium's PendulumEnv defaults (g=10.0 as gym.make gives it), and Pendulum-v1's time limit
MAX_SPEED, MAX_TORQUE, DT, G, M, L = 8.0, 2.0, 0.05, 10.0, 1.0, 1.0
MAX_EPISODE_STEPS = 200


def angle_normalize(x: np.ndarray) -> np.ndarray:
    return ((x + np.pi) % (2 * np.pi)) - np.pi


class PendulumVectorEnv:
    """``num_envs`` discrete-torque Pendulums as arrays; the :class:`mpac.envs.VectorEnv` API."""

    def __init__(self, env_id: str, num_envs: int, torque_bins: int | None = None):
        if env_id != "Pendulum-v1":
            raise ValueError(f"PendulumVectorEnv runs Pendulum-v1, not {env_id!r}")
        bins = torque_bins or 11
        if bins < 2:
            raise ValueError(f"torque_bins must be at least 2, got {bins}")
        self.num_envs = num_envs
        self.torques = np.linspace(-MAX_TORQUE, MAX_TORQUE, bins, dtype=np.float32)
        self.spec = EnvSpec(env_id, (3,), "float32", bins)
        self._rngs = [seeding.np_random()[0] for _ in range(num_envs)]
        self._theta = np.zeros(num_envs)
        self._theta_dot = np.zeros(num_envs)
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._returns = np.zeros(num_envs)
        self._high = np.array([DEFAULT_X, DEFAULT_Y])

    def _reset_one(self, i: int, seed: int | None = None) -> None:
        if seed is not None:
            self._rngs[i] = seeding.np_random(seed)[0]
        self._theta[i], self._theta_dot[i] = self._rngs[i].uniform(low=-self._high, high=self._high)
        self._elapsed[i] = 0

    def _obs(self) -> np.ndarray:
        theta, theta_dot = self._theta, self._theta_dot
        return np.stack([np.cos(theta), np.sin(theta), theta_dot], axis=-1).astype(np.float32)

    def reset(self, seeds: list[int] | None = None) -> np.ndarray:
        for i in range(self.num_envs):
            self._reset_one(i, None if seeds is None else int(seeds[i]))
        self._returns[:] = 0.0
        return self._obs()

    def step(self, actions: np.ndarray) -> StepResult:
        th, thdot = self._theta, self._theta_dot
        u = np.clip(self.torques[np.asarray(actions, dtype=np.int64)], -MAX_TORQUE, MAX_TORQUE)
        costs = angle_normalize(th) ** 2 + 0.1 * thdot**2 + 0.001 * (u**2)
        newthdot = thdot + (3 * G / (2 * L) * np.sin(th) + 3.0 / (M * L**2) * u) * DT
        newthdot = np.clip(newthdot, -MAX_SPEED, MAX_SPEED)
        self._theta = th + newthdot * DT
        self._theta_dot = newthdot
        self._elapsed += 1
        self._returns += -costs  # float64, as gymnasium gives the reward
        truncated = self._elapsed >= MAX_EPISODE_STEPS
        terminated = np.zeros(self.num_envs, dtype=bool)
        final_obs = np.zeros((self.num_envs, 3), dtype=np.float32)
        finished: list[float] = []
        if truncated.any():
            final_obs[truncated] = self._obs()[truncated]
            for i in np.flatnonzero(truncated):
                finished.append(float(self._returns[i]))
                self._returns[i] = 0.0
                self._reset_one(i)
        reward = (-costs).astype(np.float32)
        return StepResult(
            self._obs(), reward, terminated, truncated, final_obs, finished, truncated.copy()
        )

    def get_state(self) -> dict:
        """Everything needed to continue exactly where we are (the state and the generators),
        as arrays and plain types: a checkpoint loads it without unpickling objects."""
        return {
            "rngs": [rng.bit_generator.state for rng in self._rngs],
            "theta": self._theta.copy(), "theta_dot": self._theta_dot.copy(),
            "elapsed": self._elapsed.copy(), "returns": self._returns.copy(),
        }  # fmt: skip

    def set_state(self, state: dict) -> None:
        self._rngs = [generator_from_state(s) for s in state["rngs"]]
        self._theta, self._theta_dot = state["theta"].copy(), state["theta_dot"].copy()
        self._elapsed, self._returns = state["elapsed"].copy(), state["returns"].copy()

    def close(self) -> None:
        pass
