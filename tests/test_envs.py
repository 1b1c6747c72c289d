"""The environment protocol of paper/CHOICES.md."""

import ale_py
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import AtariPreprocessing, FrameStackObservation

from mpac.envs.atari import AtariVectorEnv
from mpac.envs.classic import ClassicVectorEnv

gym.register_envs(ale_py)


@pytest.mark.parametrize("env_id", ["ALE/Pong-v5", "ALE/Breakout-v5"])
def test_native_vector_env_matches_gymnasium_wrappers(env_id):
    """ale-py's native preprocessing gives the frames of gymnasium's DeepMind wrappers.

    Same seed and actions, no-op starts off on both (they draw from different RNGs). The only
    difference is the padding of the first stack: zeros natively (as SB3's VecFrameStack),
    copies of the first frame in gymnasium; after 3 steps the stacks must be identical.
    """
    native = AtariVectorEnv(env_id, 1, training=False, noop_max=0, fire_reset=False)
    reference = gym.make(env_id, frameskip=1, repeat_action_probability=0.0)
    reference = FrameStackObservation(
        AtariPreprocessing(reference, noop_max=0, frame_skip=4, screen_size=84), 4
    )
    obs_native = native.reset([3])
    obs_ref, _ = reference.reset(seed=3)
    np.testing.assert_array_equal(obs_native[0, -1], np.asarray(obs_ref)[-1])
    assert native.spec.n_actions == reference.action_space.n  # the minimal action set
    rng = np.random.default_rng(0)
    for t in range(200):
        action = int(rng.integers(reference.action_space.n))
        step = native.step(np.array([action]))
        obs_ref, reward, terminated, _, _ = reference.step(action)
        assert step.reward[0] == reward
        # At a game's end the native env has already reset; its last frame is final_obs.
        seen = step.final_obs[0] if terminated else step.obs[0]
        if t >= 3:
            np.testing.assert_array_equal(seen, np.asarray(obs_ref))
        if terminated:
            break
    assert t > 50


def test_training_env_clips_rewards_and_ends_on_life_loss_eval_env_does_not():
    train = AtariVectorEnv("ALE/Breakout-v5", 2, training=True)
    test = AtariVectorEnv("ALE/Breakout-v5", 2, training=False)
    train.reset([0, 1])
    test.reset([0, 1])
    rng = np.random.default_rng(0)
    life_losses = games_over_train = games_over_test = 0
    for _ in range(600):
        actions = rng.integers(4, size=2)
        a, b = train.step(actions), test.step(actions)
        assert set(np.unique(a.reward)) <= {-1.0, 0.0, 1.0}
        life_losses += int(a.terminated.sum())
        games_over_train += int(a.episode_done.sum())
        games_over_test += int(b.episode_done.sum())
        assert (b.terminated == b.episode_done).all() or b.truncated.any()
    assert life_losses > games_over_train >= 1  # 5 lives: terminations far outnumber games
    assert games_over_test >= 1


@pytest.mark.parametrize("drive", ["step", "send/recv"])
def test_envs_in_groups_step_exactly_as_one_vector_env(drive):
    """Split into two native vector envs (the trainer's overlap of stepping and acting), the
    same seeds and actions give the same observations, rewards, ends and game returns."""
    whole = AtariVectorEnv("ALE/Breakout-v5", 4, training=True)
    split = AtariVectorEnv("ALE/Breakout-v5", 4, training=True, groups=2)
    np.testing.assert_array_equal(whole.reset([3, 4, 5, 6]), split.reset([3, 4, 5, 6]))
    rng = np.random.default_rng(0)
    returns_whole, returns_split, ends = [], [], 0
    for _ in range(400):
        actions = rng.integers(4, size=4)
        a = whole.step(actions)
        if drive == "step":
            b = split.step(actions)
            parts = [b]
        else:  # group 1 steps while group 0's result is read, as in Trainer.collect
            for g, part in enumerate(split.groups):
                split.send(g, actions[part])
            parts = [split.recv(g) for g in range(2)]
        for name in ("obs", "reward", "terminated", "truncated", "final_obs", "episode_done"):
            got = np.concatenate([getattr(p, name) for p in parts])
            if name == "final_obs":  # read where an episode was cut only (bootstrapped); on a
                # life loss ale-py's final_obs is not the shifted stack, in either layout
                got, want = got[a.truncated], a.final_obs[a.truncated]
            else:
                want = getattr(a, name)
            np.testing.assert_array_equal(want, got, err_msg=name)
        returns_whole += a.episode_returns
        returns_split += [r for p in parts for r in p.episode_returns]
        ends += int(a.terminated.sum())
    assert ends >= 4 and sorted(returns_whole) == sorted(returns_split)


def test_pendulum_is_discretised_into_11_torques():
    env = ClassicVectorEnv("Pendulum-v1", 2, torque_bins=11)
    assert env.spec.n_actions == 11
    np.testing.assert_allclose(env.envs[0].torques, np.linspace(-2, 2, 11))
    env.reset([0, 1])
    step = None
    for _ in range(200):
        step = env.step(np.array([0, 10]))
    assert step.truncated.all() and not step.terminated.any()  # the 200-step time limit
    assert len(step.episode_returns) == 2
