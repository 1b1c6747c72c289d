"""Record a person playing an ALE game, as a demonstration file of the ``mpac.demos`` format.

``python -m mpac.record env=ms_pacman episodes=6 out=demos/ms_pacman_human.npz [seed=0] [fps=15]
[zoom=4]`` opens a window (gymnasium's ``play`` utility, which needs pygame and a display) and
plays the game with the keyboard: for Ms. Pac-Man w/a/s/d and their pairs for the diagonals, no key
for NOOP, Esc or closing the window to stop early. Recording stops after ``episodes`` whole games
(default 6, as the paper's non-expert human gave); whatever was played is then written atomically
to ``out``, a last unfinished game included (its end marked as the recording's end).

The game the person sees is the one the agent learns on: v5 with frame skip 1 and no sticky
actions, the minimal action set, then the agent's preprocessing (30 no-op starts, frame skip 4 with
a max over the last two frames, 84x84 grayscale, a stack of 4 with zeros before the first frame,
whole games). Its observations equal those of ``mpac.envs.atari.AtariVectorEnv`` frame for frame
(tests/test_demos.py checks it), so the file loads into a training run of that env. At ``fps=15``
agent steps per second the game runs at its real speed of 60 frames per second.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from mpac.demos import Demos, make_demos, save_demos
from mpac.envs import EnvSpec
from mpac.errors import ConfigError
from mpac.seeding import RunSeeds


def make_play_env(env_id: str, noop_max: int = 30) -> gym.Env:
    """A single gymnasium ALE env with the agent's observation preprocessing, rendering RGB."""
    import ale_py
    from gymnasium.wrappers import AtariPreprocessing, FrameStackObservation

    gym.register_envs(ale_py)
    env = gym.make(env_id, frameskip=1, repeat_action_probability=0.0, full_action_space=False,
                   render_mode="rgb_array")  # fmt: skip
    env = AtariPreprocessing(env, noop_max=noop_max, frame_skip=4, screen_size=84,
                             grayscale_obs=True, terminal_on_life_loss=False)  # fmt: skip
    return FrameStackObservation(env, 4, padding_type="zero")


def spec_of(env: gym.Env, env_id: str) -> EnvSpec:
    space = env.observation_space
    return EnvSpec(env_id, tuple(space.shape), str(space.dtype), int(env.action_space.n))


class HumanRecorder:
    """Collects the transitions gymnasium's ``play`` reports to its callback.

    ``stop`` is called once ``episodes`` episodes have ended (the command line posts a pygame QUIT
    event there, which ends ``play``); a test can drive ``callback`` with scripted actions.
    """

    def __init__(self, episodes: int | None = None, stop: Callable[[], None] | None = None):
        self.episodes = episodes
        self.stop = stop
        self.rows: dict[str, list] = {"obs": [], "actions": [], "rewards": [], "terminated": [],
                                      "episode_ends": []}  # fmt: skip

    @property
    def finished_episodes(self) -> int:
        return sum(self.rows["episode_ends"])

    def callback(self, obs_t: Any, obs_tp1: Any, action: int, reward: float, terminated: bool,
                 truncated: bool, info: dict) -> None:  # fmt: skip
        if isinstance(obs_t, tuple):  # play() passes reset()'s (obs, info) after each reset
            obs_t = obs_t[0]
        self.rows["obs"].append(np.asarray(obs_t).copy())
        self.rows["actions"].append(int(action))
        self.rows["rewards"].append(float(reward))
        self.rows["terminated"].append(bool(terminated))
        self.rows["episode_ends"].append(bool(terminated or truncated))
        done = self.episodes is not None and self.finished_episodes >= self.episodes
        if done and (terminated or truncated) and self.stop is not None:
            self.stop()

    def demos(self, env_name: str, spec: EnvSpec, seed: int | None, player: str) -> Demos:
        if not self.rows["actions"]:
            raise ConfigError("nothing was played, so nothing was recorded")
        arrays = {k: np.asarray(v) for k, v in self.rows.items()}
        source = {"kind": "human", "player": player, "tool": "gymnasium.utils.play"}
        return make_demos(**arrays, env=env_name, spec=spec, source=source, seed=seed)


def check_display() -> None:
    """On Linux, refuse to start without a display: SDL would fall back to an invisible window
    and record a game nobody played."""
    names = ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
    if sys.platform.startswith("linux") and not any(os.environ.get(n) for n in names):
        raise ConfigError("no display (DISPLAY is not set): mpac.record needs a screen")


def post_quit() -> None:
    import pygame

    pygame.event.post(pygame.event.Event(pygame.QUIT))


def play_and_record(env: gym.Env, recorder: HumanRecorder, *, seed: int, fps: int,
                    zoom: float) -> None:  # fmt: skip
    """Let a person play ``env`` through gymnasium's play utility, feeding ``recorder``.

    The env is seeded here, once: ``play`` would reset every game with the same seed otherwise.
    """
    try:
        import pygame
        from gymnasium.utils.play import play
    except ImportError as exc:
        raise ConfigError(f"mpac.record needs pygame ({exc}); pip install pygame") from exc
    env.reset(seed=RunSeeds(seed).one("demo_env"))
    try:
        play(env, fps=fps, zoom=zoom, callback=recorder.callback, noop=0)
    except pygame.error as exc:
        raise ConfigError(f"cannot open a game window ({exc}); a display is needed") from exc


KNOWN = ("env", "episodes", "out", "seed", "fps", "zoom", "player")


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    try:
        options = dict(re.match(r"^(\w+)=(.*)$", a).groups() for a in args if "=" in a)
        unknown = [a for a in args if "=" not in a or a.split("=")[0] not in KNOWN]
        if unknown:
            raise ConfigError(f"unknown argument {unknown[0]!r}; known: {', '.join(KNOWN)}")
        if "out" not in options:
            raise ConfigError("missing out=<file>")
        from mpac.config import compose_config

        cfg = compose_config(
            ["algo=a2c", "preferences=[]", f"env={options.get('env', 'ms_pacman')}"]
        )
        if cfg.env.kind != "atari":
            raise ConfigError(f"mpac.record plays ALE games; {cfg.env.name} is {cfg.env.kind}")
        check_display()
        episodes, seed = int(options.get("episodes", 6)), int(options.get("seed", 0))
        recorder = HumanRecorder(episodes, stop=post_quit)
        env = make_play_env(cfg.env.id)
        spec = spec_of(env, cfg.env.id)
        play_and_record(env, recorder, seed=seed, fps=int(options.get("fps", 15)),
                        zoom=float(options.get("zoom", 4)))  # fmt: skip
        player = options.get("player", os.environ.get("USER", "unknown"))
        demos = recorder.demos(cfg.env.name, spec, seed, player)
        save_demos(demos, options["out"])
    except (ConfigError, ValueError) as exc:
        print(f"mpac.record: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {options['out']}: {len(demos)} transitions, {demos.meta['episodes']} episodes, "
          f"returns {demos.meta['episode_returns']}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
