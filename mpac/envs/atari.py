"""ALE games through ale-py's native multithreaded vector env.

The protocol (paper/CHOICES.md): v5 games with frameskip 1 and no sticky actions, the minimal action
set, then DeepMind preprocessing done natively by ``ale_py.AtariVectorEnv``: up to 30 no-op starts,
frame skip 4 with a max over the last two frames, 84x84 grayscale, a stack of 4, FIRE on reset.
Training envs also signal a life loss as a termination (the game goes on) and the agent learns from
the reward clipped to its sign; evaluation envs play whole games on the raw reward.
"""

from __future__ import annotations

import ale_py
import gymnasium as gym
import numpy as np

from mpac.envs.base import Act, EnvSpec, Record, StepResult, steps_in_turn

# Gymnasium id -> ale-py ROM name, for the games of Table 1.
GAMES = {
    "ALE/BeamRider-v5": "beam_rider",
    "ALE/Breakout-v5": "breakout",
    "ALE/MsPacman-v5": "ms_pacman",
    "ALE/Pong-v5": "pong",
    "ALE/Qbert-v5": "qbert",
    "ALE/Seaquest-v5": "seaquest",
    "ALE/SpaceInvaders-v5": "space_invaders",
}

MAX_FRAMES_PER_EPISODE = 108_000  # 30 minutes of play, the usual ALE cap


class AtariVectorEnv:
    """A thin adapter of ``ale_py.AtariVectorEnv`` to :class:`mpac.envs.VectorEnv`.

    With ``groups > 1`` the envs are split into that many native vector envs (each with its own
    threads), so that one group steps while the trainer computes another group's actions:
    ``send(g, actions)`` starts group ``g``'s step and ``recv(g)`` waits for it. ``step`` sends to
    every group, then receives from each in order. Env ``i`` gets the same seed and hence the same
    trajectory however the envs are grouped (tests/test_envs.py)."""

    def __init__(
        self,
        env_id: str,
        num_envs: int,
        *,
        training: bool,
        num_threads: int = 0,
        groups: int = 1,
        noop_max: int = 30,
        fire_reset: bool = True,
        max_frames_per_episode: int = MAX_FRAMES_PER_EPISODE,
    ):
        if env_id not in GAMES:
            raise ValueError(f"unknown ALE game {env_id!r}; known: {sorted(GAMES)}")
        if groups < 1 or num_envs % groups:
            raise ValueError(f"{num_envs} envs do not split into {groups} equal groups")
        self.training = training
        self.num_envs = num_envs
        size = num_envs // groups
        self.groups = [slice(g * size, (g + 1) * size) for g in range(groups)]
        self.envs = [
            ale_py.AtariVectorEnv(
                GAMES[env_id],
                size,
                num_threads=num_threads,
                repeat_action_probability=0.0,
                full_action_space=False,
                frameskip=4,
                maxpool=True,
                img_height=84,
                img_width=84,
                grayscale=True,
                stack_num=4,
                noop_max=noop_max,
                use_fire_reset=fire_reset,
                episodic_life=False,
                life_loss_info=training,  # a life loss ends the episode for learning, not the game
                reward_clipping=False,  # clipped here, so that whole-game returns stay measurable
                max_num_frames_per_episode=max_frames_per_episode,
                autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
            )
            for _ in self.groups
        ]
        env = self.envs[0]
        shape = tuple(env.single_observation_space.shape)
        self.spec = EnvSpec(env_id, shape, "uint8", int(env.single_action_space.n))
        self._game_returns = np.zeros(num_envs)
        self._frame_number = np.zeros(num_envs, dtype=np.int64)

    def reset(self, seeds: list[int] | None = None) -> np.ndarray:
        obs = []
        for env, part in zip(self.envs, self.groups, strict=True):
            seed = None if seeds is None else np.asarray(seeds[part], dtype=np.int64)
            group_obs, info = env.reset(seed=seed)
            obs.append(group_obs)
            self._frame_number[part] = info["episode_frame_number"]
        self._game_returns[:] = 0.0
        return np.concatenate(obs)

    def send(self, group: int, actions: np.ndarray) -> None:
        """Start stepping group ``group`` with its envs' actions; returns at once."""
        self.envs[group].send(actions.astype(np.int32))

    def recv(self, group: int) -> StepResult:
        """Wait for group ``group``'s step; the result covers that group's envs only."""
        part = self.groups[group]
        obs, raw_reward, terminated, truncated, info = self.envs[group].recv()
        self._game_returns[part] += raw_reward
        frame = info["episode_frame_number"].astype(np.int64)
        # The game restarted (and its frame counter with it) exactly where it was over.
        game_over = (terminated | truncated) & (frame < self._frame_number[part])
        self._frame_number[part] = frame
        returns = self._game_returns[part]  # a view: the reset below writes through
        finished = [float(r) for r in returns[game_over]]
        returns[game_over] = 0.0
        reward = np.sign(raw_reward).astype(np.float32) if self.training else raw_reward
        final_obs = info.get("final_obs", obs)
        return StepResult(
            obs, reward.astype(np.float32), terminated, truncated, final_obs, finished, game_over
        )

    def step(self, actions: np.ndarray) -> StepResult:
        for g, part in enumerate(self.groups):
            self.send(g, actions[part])
        if len(self.groups) == 1:
            return self.recv(0)
        results = [self.recv(g) for g in range(len(self.groups))]
        return StepResult(
            *(np.concatenate([getattr(r, name) for r in results])
              for name in ("obs", "reward", "terminated", "truncated", "final_obs")),
            [ret for r in results for ret in r.episode_returns],
            np.concatenate([r.episode_done for r in results]),
        )  # fmt: skip

    def run_steps(self, obs: np.ndarray, steps: int, act: Act, record: Record) -> np.ndarray:
        """:func:`mpac.envs.base.run_steps`, pipelined over the groups: group g's actions for
        step t are computed while group g-1 (or the last group, from step t-1) is stepping.
        Every env still steps once per step, the groups in a fixed order, on actions from its
        own latest observation, so any grouping gives the same trajectories."""
        if len(self.groups) == 1:
            return steps_in_turn(self, obs, steps, act, record)
        for t in range(steps):
            for g, part in enumerate(self.groups):
                if t > 0:
                    step = self.recv(g)
                    record(t - 1, part, step)
                    group_obs = step.obs
                else:
                    group_obs = obs[part]
                self.send(g, act(t, part, group_obs))
        last = np.empty_like(obs)
        for g, part in enumerate(self.groups):
            step = self.recv(g)
            record(steps - 1, part, step)
            last[part] = step.obs
        return last

    def get_state(self) -> None:
        """ale-py's vector env cannot snapshot its emulators: a resumed run re-seeds instead."""
        return None

    def close(self) -> None:
        for env in self.envs:
            env.close()
