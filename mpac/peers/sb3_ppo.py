"""Stable-Baselines3's PPO as a peer: ``python -m mpac.train algo=sb3_ppo env=...``.

The peer trains ``stable_baselines3.PPO`` with rl-baselines3-zoo's Atari hyperparameters
(``hyperparams/ppo.yml``, key ``atari``; ``mpac/conf/algo/sb3_ppo.yaml`` holds them, and
``paper/CHOICES.md`` cites each and says where ours differ) and, like the A2C peer
(:mod:`mpac.peers.sb3`, whose env adapter, evaluation policy and weight copy it reuses), writes
our run files: ``config.yaml``, ``metrics.csv`` with the same columns, ``summary.json`` with the
same keys and ``policy.pt`` in our format. :class:`SB3PPO` is a :class:`mpac.learner.Learner`:
our run driver (:func:`mpac.run.run`) trains, checkpoints and publishes it, and it is evaluated
by *our* code (:meth:`mpac.learner.Learner.evaluate`: the same test env, episodes, step cap,
seeds and action sampling) at env step 0 and after every epoch of ``steps_per_epoch x num_envs``
env steps.

How each setting maps (ours -> SB3):

- envs: :func:`mpac.envs.make_train_env` as an SB3 ``VecEnv`` (:class:`OurVecEnv`), the same
  emulators and preprocessing as every run here (ALE: ``ale_py.AtariVectorEnv``'s DeepMind
  pipeline, frame stack 4, life loss as termination, reward clipped to its sign: what the zoo's
  ``AtariWrapper`` and ``frame_stack: 4`` do), ``env.num_envs`` of them (SB3's ``n_envs``; 16 on
  ALE where the zoo has 8: the budget stays that of every other run), seeded by our
  ``train_envs`` stream; ``algo.reward_scale`` -> the reward handed to SB3 (Pendulum: 0.1);
- truncation: SB3 bootstraps ``r + gamma V(final_obs)`` from the ``terminal_observation`` and
  ``TimeLimit.truncated`` infos :class:`OurVecEnv` gives;
- network: ``CnnPolicy`` (SB3's ``NatureCNN``, the zoo's policy) or ``MlpPolicy`` with our
  2x512 trunk (:class:`mpac.peers.sb3.SharedMLP`), ``net_arch=[]``, one shared trunk
  (``env.shared_trunk=false`` -> ``share_features_extractor=False``), ``ortho_init=True``
  (SB3's default: gains sqrt 2, 0.01 policy head, 1 value head), frames / 255;
- optimiser: ``torch.optim.Adam`` with ``eps=algo.adam_eps`` (1e-5: SB3's own for Adam);
  ``algo.lr`` -> ``learning_rate``, constant or, with ``algo.lr_schedule=linear`` (the zoo's
  ``lin_2.5e-4``), :class:`ZooLinearSchedule`;
- ``algo.n_steps`` -> ``n_steps`` (per env and rollout), ``algo.n_epochs`` -> ``n_epochs``,
  ``algo.batch_size`` -> ``batch_size``, ``algo.gamma`` -> ``gamma``, ``algo.gae_lambda`` ->
  ``gae_lambda``, ``algo.clip_range`` (+ ``algo.clip_range_schedule``) -> ``clip_range``,
  ``algo.normalize_advantage`` -> ``normalize_advantage``; no value clipping
  (``clip_range_vf=None``) and no ``target_kl``, SB3's and the zoo's defaults;
- loss: ``algo.entropy_coef`` -> ``ent_coef``, ``algo.value_coef`` -> ``vf_coef`` (``mean (R -
  V)^2`` on the GAE returns), ``algo.max_grad_norm`` -> ``max_grad_norm``;
- schedules: the zoo's linear schedules fall from their value to 0 over the run's whole budget,
  ``budget.epochs x budget.steps_per_epoch x env.num_envs`` env steps (SB3 would read one
  ``learn`` call, an epoch, as the whole run), at ``1 - env_steps / budget`` after each rollout,
  as SB3 computes it; a resumed run reads the same env steps and so the same values;
- epochs and rollouts: one ``learn(steps_per_epoch * num_envs)`` per epoch, continuing
  (``reset_num_timesteps=False``), and an epoch may end inside a rollout: the rollout buffer
  (:class:`CarriedRolloutBuffer`) keeps its steps and the next epoch goes on filling it, so every
  update is on ``n_steps`` steps of every env, whatever the budget (the env steps between
  evaluations need not be a multiple of ``n_steps``), and the steps of an unfinished last rollout
  are never trained on (the zoo overshoots its budget to the next whole rollout instead);
- ``seed`` -> SB3's ``seed`` (Python, NumPy and torch; the minibatch shuffle draws from NumPy),
  from our ``sb3`` stream; ``device``; ``threads`` -> ``torch.set_num_threads``;
- columns: ``updates`` counts gradient steps (``n_epochs x ceil(n_steps x num_envs /
  batch_size)`` per rollout), as our trainer's count its one step per rollout; ``loss/*`` are
  the epoch's means over those steps of SB3's per-minibatch losses (``loss/policy`` the clipped
  surrogate, ``loss/entropy`` the mean entropy, i.e. minus SB3's ``entropy_loss``).

Not the same as ours, or as the zoo: the random streams (one seed gives a statistically
equivalent run, not a replay of another library's); a non-finite loss is caught after SB3's
update, not before it. A killed run resumes from its last epoch's checkpoint (SB3's policy and
Adam state, its counters, the unfinished rollout, our envs' state and the RNG states): exactly
where the envs can be snapshotted (classic control), else, on ALE, with the training envs
re-seeded by epoch, the unfinished rollout kept and each of its episodes ended at the
checkpoint as a time limit ends one (its last reward bootstraps from the value of the state it
reached). ``precision=bf16`` and preferences are refused (:mod:`mpac.config`). On classic
control the peer runs with the same settings: the zoo's classic-control rows are tuned per env,
and its Pendulum row is for continuous torques, so there it checks the mechanics rather than
stands for a tuned PPO.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.utils import obs_as_tensor
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from mpac.envs import make_eval_env, make_train_env
from mpac.envs.base import VectorEnv
from mpac.learner import EpochStats, NonFiniteError, pick_device
from mpac.peers.sb3 import SB3A2C, EvalPolicy, OurVecEnv, SharedMLP
from mpac.seeding import RunSeeds

# what a checkpoint keeps of an unfinished rollout (returns and advantages wait for its end)
ROLLOUT_FIELDS = ("observations", "actions", "rewards", "episode_starts", "values", "log_probs")


class ZooLinearSchedule:
    """rl-baselines3-zoo's ``lin_<value>`` (``SimpleLinearSchedule``): ``value x
    progress_remaining``, the value at the start of the budget and 0 at its end."""

    def __init__(self, initial_value: float):
        self.initial_value = float(initial_value)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial_value

    def __repr__(self) -> str:
        return f"ZooLinearSchedule({self.initial_value})"


def schedule(kind: str, value: float) -> float | ZooLinearSchedule:
    """An ``algo.*_schedule`` of :data:`mpac.config.SCHEDULES` as SB3 takes it."""
    return ZooLinearSchedule(value) if kind == "linear" else float(value)


def budget_env_steps(cfg: Any) -> int:
    """The env steps of the whole run, the schedules' horizon: the same after a resume."""
    return cfg.budget.epochs * cfg.budget.steps_per_epoch * cfg.env.num_envs


class CarriedRolloutBuffer(RolloutBuffer):
    """SB3's rollout buffer, kept when a ``learn`` call (an epoch) ends before it is full, so
    that the next one goes on filling it; returns and advantages are computed once it is."""

    def reset(self) -> None:
        if 0 < self.pos < self.buffer_size:  # an unfinished rollout: carried over
            return
        super().reset()

    def compute_returns_and_advantage(self, last_values: torch.Tensor, dones: np.ndarray) -> None:
        if self.full:
            super().compute_returns_and_advantage(last_values, dones)


def make_sb3_ppo(
    cfg: Any, env: VectorEnv, device: str | torch.device = "cpu", cls: type[PPO] = PPO
) -> PPO:
    """SB3 PPO (or ``cls``) with our config's settings (``cfg`` a composed :mod:`mpac.config`
    config of ``algo=sb3_ppo``) on ``env``, one of our training envs."""
    algo = cfg.algo
    policy_kwargs: dict[str, Any] = {
        "optimizer_class": torch.optim.Adam,
        "optimizer_kwargs": {"eps": algo.adam_eps},
        "net_arch": [],
        "share_features_extractor": bool(cfg.env.shared_trunk),
        "ortho_init": True,
        "normalize_images": True,
    }
    if cfg.env.network == "cnn":
        policy = "CnnPolicy"
    else:
        policy = "MlpPolicy"
        policy_kwargs["features_extractor_class"] = SharedMLP
    model = cls(
        policy, OurVecEnv(env, cfg.seed, algo.reward_scale),
        learning_rate=schedule(algo.lr_schedule, algo.lr), n_steps=algo.n_steps,
        batch_size=algo.batch_size, n_epochs=algo.n_epochs, gamma=algo.gamma,
        gae_lambda=algo.gae_lambda, clip_range=schedule(algo.clip_range_schedule, algo.clip_range),
        normalize_advantage=algo.normalize_advantage, ent_coef=algo.entropy_coef,
        vf_coef=algo.value_coef, max_grad_norm=algo.max_grad_norm,
        rollout_buffer_class=CarriedRolloutBuffer, policy_kwargs=policy_kwargs,
        device=str(device), seed=RunSeeds(cfg.seed).one("sb3"), verbose=0,
    )  # fmt: skip
    # a logger that writes nothing (else every learn() call makes a /tmp/SB3-<time> folder)
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


class TrackedPPO(PPO):
    """SB3's PPO whose rollouts run across epochs and whose schedules span the run's budget
    (``budget_steps``); it counts its gradient steps, adds each update's losses to ``stats`` and
    stops on a non-finite one, as our trainer does."""

    stats: EpochStats | None = None
    budget_steps: int = 0
    gradient_steps: int = 0

    def collect_rollouts(
        self, env: VecEnv, callback: BaseCallback, rollout_buffer: RolloutBuffer,
        n_rollout_steps: int,
    ) -> bool:  # fmt: skip
        """SB3's, up to the end of the rollout or of the epoch, whichever comes first; True
        (then ``learn`` updates on it) once the rollout is whole."""
        room = n_rollout_steps if rollout_buffer.full else n_rollout_steps - rollout_buffer.pos
        epoch_left = (self._total_timesteps - self.num_timesteps) // env.num_envs
        super().collect_rollouts(env, callback, rollout_buffer, min(room, epoch_left))
        return rollout_buffer.full

    def _update_current_progress_remaining(self, num_timesteps: int, total_timesteps: int) -> None:
        # over the whole run, not over this learn() call (an epoch)
        horizon = self.budget_steps or total_timesteps
        super()._update_current_progress_remaining(num_timesteps, horizon)

    def train(self) -> None:
        super().train()
        logged = self.logger.name_to_value
        losses = {
            "policy": logged["train/policy_gradient_loss"],
            "value": logged["train/value_loss"],
            "entropy": -logged["train/entropy_loss"],
        }
        steps = self.n_epochs * math.ceil(self.n_steps * self.n_envs / self.batch_size)
        self.gradient_steps += steps
        for name, value in losses.items():
            if not math.isfinite(value):
                label = name if name == "entropy" else f"{name} loss"
                raise NonFiniteError(
                    f"non-finite {label} by gradient step {self.gradient_steps} (env step "
                    f"{self.num_timesteps})"
                )
        if self.stats is not None:
            self.stats.updates += steps
            for name, value in losses.items():  # SB3's are means over the steps
                self.stats.add(name, value * steps, self.stats.loss_sums)


class SB3PPO(SB3A2C):
    """SB3's PPO as a :class:`mpac.learner.Learner`: trained by SB3, evaluated, logged,
    checkpointed and published by our code (the A2C peer's, with the rollout carried over)."""

    def __init__(self, cfg: DictConfig):
        self.cfg = cfg
        self.device = pick_device(cfg.device)
        torch.set_num_threads(cfg.threads)
        self.seeds = RunSeeds(cfg.seed)
        self.seeds.seed_globals()
        env = make_train_env(cfg.env, num_threads=cfg.threads)
        self.eval_env = make_eval_env(cfg.env, cfg.budget.eval_episodes, num_threads=cfg.threads)
        self.spec = env.spec
        self.model = make_sb3_ppo(cfg, env, self.device, cls=TrackedPPO)
        self.model.budget_steps = budget_env_steps(cfg)
        self.venv = self.model.get_env()
        assert isinstance(self.venv, OurVecEnv)  # SB3 adds no wrapper to channels-first frames
        self.policy = EvalPolicy(self.model.policy)
        self.eval_generator = self.seeds.generator("eval_actions")
        self.eval_seeded = False

    @property
    def updates(self) -> int:
        return self.model.gradient_steps

    def state_dict(self) -> dict:
        """The A2C peer's state, the gradient steps and the unfinished rollout."""
        state = super().state_dict()
        buffer = self.model.rollout_buffer
        pos = 0 if buffer.full else buffer.pos  # a full one has been trained on
        state["gradient_steps"] = self.model.gradient_steps
        state["rollout"] = {
            "pos": pos,
            **{k: getattr(buffer, k)[:pos].copy() for k in ROLLOUT_FIELDS},
        }
        return state

    def load_state_dict(self, state: dict, epoch: int) -> bool:
        """The A2C peer's, then the unfinished rollout; where the envs are re-seeded, each of
        its episodes ends at the checkpoint, as a time limit ends one."""
        exact = super().load_state_dict(state, epoch)
        model = self.model
        model.gradient_steps = state["gradient_steps"]
        rollout, buffer = state["rollout"], model.rollout_buffer
        pos = rollout["pos"]
        for key in ROLLOUT_FIELDS:
            getattr(buffer, key)[:pos] = rollout[key]
        buffer.pos = pos
        if pos and not exact:
            self._end_episodes_at(pos, state["last_obs"], state["last_episode_starts"])
        return exact

    def _end_episodes_at(self, pos: int, last_obs: np.ndarray, starts: np.ndarray) -> None:
        """SB3's time-limit bootstrap on the rollout's last step for the episodes still running
        (``r + gamma V(s')``); the re-seeded envs' first step starts new ones."""
        model = self.model
        with torch.no_grad():
            values = model.policy.predict_values(obs_as_tensor(last_obs, model.device))
        running = ~np.asarray(starts, dtype=bool)
        values = values.flatten().cpu().numpy()
        model.rollout_buffer.rewards[pos - 1, running] += model.gamma * values[running]

    def final_policy(self) -> dict:
        """``policy.pt`` as our trainer writes it: loadable by :func:`mpac.demos.load_policy`."""
        published = super().final_policy()
        published["meta"]["peer"] = "stable-baselines3 PPO"
        return published
