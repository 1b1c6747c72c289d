"""The array Pendulum gives the gymnasium Pendulum's numbers bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from mpac.envs.classic import ClassicVectorEnv
from mpac.envs.pendulum import PendulumVectorEnv

FIELDS = ("obs", "reward", "terminated", "truncated", "episode_done")


@pytest.mark.parametrize(("bins", "n"), [(11, 8), (5, 3)])
def test_same_as_gymnasium(bins, n):
    seeds = [7 * i + 1 for i in range(n)]
    gym_env, vec_env = (
        ClassicVectorEnv("Pendulum-v1", n, bins),
        PendulumVectorEnv("Pendulum-v1", n, bins),
    )
    assert gym_env.spec == vec_env.spec
    assert np.array_equal(gym_env.reset(seeds), vec_env.reset(seeds))
    rng = np.random.default_rng(0)
    for t in range(450):  # two time limits, and a re-seeded reset between them
        actions = rng.integers(bins, size=n)
        a, b = gym_env.step(actions), vec_env.step(actions)
        for name in FIELDS:
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and np.array_equal(x, y), (t, name)
        ended = a.terminated | a.truncated
        assert np.array_equal(a.final_obs[ended], b.final_obs[ended])
        assert a.episode_returns == b.episode_returns
        if t == 300:
            assert np.array_equal(gym_env.reset([s + 1 for s in seeds]),
                                  vec_env.reset([s + 1 for s in seeds]))  # fmt: skip


def test_state_round_trip():
    env = PendulumVectorEnv("Pendulum-v1", 4)
    env.reset([1, 2, 3, 4])
    state = env.get_state()
    actions = np.array([0, 3, 7, 10])
    first = [env.step(actions).obs for _ in range(250)]
    env.set_state(state)
    assert all(np.array_equal(x, env.step(actions).obs) for x in first)


def test_refuses_other_envs():
    with pytest.raises(ValueError, match="Pendulum-v1"):
        PendulumVectorEnv("CartPole-v1", 2)
