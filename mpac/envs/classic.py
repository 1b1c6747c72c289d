"""Classic-control environments: Pendulum with a discretised torque, Acrobot, CartPole."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from mpac.envs.base import EnvSpec, StepResult, generator_from_state


class DiscretePendulum(gym.ActionWrapper):
    """Pendulum-v1 with its torque in [-2, 2] discretised into ``bins`` evenly spaced values.

    The paper's entropy preference is a KL to a uniform distribution over a finite action set, so
    its Pendulum must have had discrete actions; 11 bins give log 11 = 2.40 > 2.0, the paper's
    entropy threshold, so that constraint can bind.
    """

    def __init__(self, env: gym.Env, bins: int = 11):
        super().__init__(env)
        if bins < 2:
            raise ValueError(f"torque_bins must be at least 2, got {bins}")
        low, high = float(env.action_space.low[0]), float(env.action_space.high[0])
        self.torques = np.linspace(low, high, bins, dtype=np.float32)
        self.action_space = gym.spaces.Discrete(bins)

    def action(self, action: int) -> np.ndarray:
        return self.torques[int(action)][None]


def _make_one(env_id: str, torque_bins: int | None) -> gym.Env:
    env = gym.make(env_id)
    if env_id.startswith("Pendulum"):
        env = DiscretePendulum(env, torque_bins or 11)
    return env


# What a step or reset changes in gymnasium's classic-control envs and the wrappers gym.make
# puts around them, besides the generators: the physical state, CartPole's after-the-end counter,
# TimeLimit's step count and OrderEnforcing's flag. Nothing else of theirs changes after make.
_MUTABLE = ("state", "steps_beyond_terminated", "_elapsed_steps", "_has_reset")


def _layers(env: gym.Env) -> list[gym.Env]:
    """The wrappers from the outside in, then the env itself."""
    layers = [env]
    while isinstance(layers[-1], gym.Wrapper):
        layers.append(layers[-1].env)
    return layers


def _env_state(env: gym.Env) -> dict:
    """One env's mutable state, layer by layer, and its generators' states."""
    copy = lambda v: v.copy() if isinstance(v, np.ndarray) else v  # noqa: E731
    return {
        "layers": [{k: copy(v) for k, v in vars(layer).items() if k in _MUTABLE}
                   for layer in _layers(env)],
        "np_random": env.unwrapped.np_random.bit_generator.state,
        "action_space": env.action_space.np_random.bit_generator.state,
    }  # fmt: skip


def _set_env_state(env: gym.Env, state: dict) -> None:
    for layer, values in zip(_layers(env), state["layers"], strict=True):
        for key, value in values.items():
            setattr(layer, key, value.copy() if isinstance(value, np.ndarray) else value)
    env.unwrapped.np_random = generator_from_state(state["np_random"])
    env.action_space._np_random = generator_from_state(state["action_space"])


class ClassicVectorEnv:
    """``num_envs`` copies of a classic-control env, stepped in this process (they are cheap)."""

    def __init__(self, env_id: str, num_envs: int, torque_bins: int | None = None):
        self.envs = [_make_one(env_id, torque_bins) for _ in range(num_envs)]
        self.num_envs = num_envs
        space = self.envs[0].observation_space
        self.spec = EnvSpec(env_id, tuple(space.shape), "float32", int(self.envs[0].action_space.n))
        self._returns = np.zeros(num_envs)
        self._obs = np.zeros((num_envs, *space.shape), dtype=np.float32)

    def reset(self, seeds: list[int] | None = None) -> np.ndarray:
        for i, env in enumerate(self.envs):
            obs, _ = env.reset(seed=None if seeds is None else int(seeds[i]))
            env.action_space.seed(None if seeds is None else int(seeds[i]))
            self._obs[i] = obs
        self._returns[:] = 0.0
        return self._obs.copy()

    def step(self, actions: np.ndarray) -> StepResult:
        n = self.num_envs
        reward = np.zeros(n, dtype=np.float32)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        final_obs = np.zeros_like(self._obs)
        finished: list[float] = []
        for i, env in enumerate(self.envs):
            obs, r, term, trunc, _ = env.step(actions[i])
            reward[i], terminated[i], truncated[i] = r, term, trunc
            self._returns[i] += r
            if term or trunc:
                final_obs[i] = obs
                finished.append(float(self._returns[i]))
                self._returns[i] = 0.0
                obs, _ = env.reset()
            self._obs[i] = obs
        done = terminated | truncated
        return StepResult(
            self._obs.copy(), reward, terminated, truncated, final_obs, finished, done
        )

    def get_state(self) -> dict:
        """Everything needed to continue exactly where we are (env states and RNGs), as arrays
        and plain types (no pickled objects)."""
        return {"envs": [_env_state(env) for env in self.envs],
                "returns": self._returns.copy(), "obs": self._obs.copy()}  # fmt: skip

    def set_state(self, state: dict) -> None:
        for env, env_state in zip(self.envs, state["envs"], strict=True):
            _set_env_state(env, env_state)
        self._returns, self._obs = state["returns"].copy(), state["obs"].copy()

    def close(self) -> None:
        for env in self.envs:
            env.close()
