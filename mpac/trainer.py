"""The training loop: A2C, and M-PAC when preferences are given (A2C is M-PAC with K = 0).

Each update: collect ``n_steps`` steps of every env; let each preference prepare (e.g. train a
discriminator); one forward pass; descend ``mpac_loss`` in theta; ascend the multipliers; let each
preference react (e.g. the Polyak update). :class:`Trainer` is a :class:`mpac.learner.Learner`:
the run driver (:func:`mpac.run.run`) trains it an epoch at a time, evaluates and checkpoints it.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from omegaconf import DictConfig

from mpac.envs import StepResult, make_eval_env, make_train_env, run_steps
from mpac.learner import (
    EpochStats,
    Learner,
    NonFiniteError,
    load_rng_states,
    pick_device,
    pick_precision,
    rng_states,
)
from mpac.networks import ActorCritic
from mpac.objective import (
    LagrangeMultipliers,
    Multipliers,
    PIDLagrangeMultipliers,
    a2c_loss,
    mpac_loss,
)
from mpac.preferences import Preference, PreferenceContext, build_preference
from mpac.returns import nstep_returns
from mpac.rollout import Rollout
from mpac.seeding import RunSeeds
from mpac.tracking import update_scalars


@dataclass(frozen=True)
class LoopParams:
    """The config values the training loop reads every step, as plain Python numbers (an
    OmegaConf attribute lookup costs ~10 us; the loop made thousands per epoch)."""

    n_steps: int
    num_envs: int
    gamma: float
    reward_scale: float
    entropy_coef: float
    value_coef: float
    max_grad_norm: float

    @classmethod
    def of(cls, cfg: DictConfig) -> LoopParams:
        a = cfg.algo
        return cls(int(a.n_steps), int(cfg.env.num_envs), float(a.gamma), float(a.reward_scale),
                   float(a.entropy_coef), float(a.value_coef), float(a.max_grad_norm))  # fmt: skip


class Trainer(Learner):
    def __init__(self, cfg: DictConfig):
        self.cfg = cfg
        self.device = pick_device(cfg.device)
        torch.set_num_threads(cfg.threads)
        self.seeds = RunSeeds(cfg.seed)
        self.seeds.seed_globals()
        self.env = make_train_env(cfg.env, num_threads=cfg.threads)
        self.eval_env = make_eval_env(cfg.env, cfg.budget.eval_episodes, num_threads=cfg.threads)
        self.spec = self.env.spec
        self.hp = LoopParams.of(cfg)
        self.policy = ActorCritic(cfg.env.network, self.spec.obs_shape, self.spec.n_actions,
                                   shared=cfg.env.shared_trunk)  # fmt: skip
        self.policy.to(self.device)
        self.precision = pick_precision(cfg.precision, self.device, cfg.env.network)
        if cfg.env.network == "cnn":
            # oneDNN's convolutions are fastest channels-last, in bf16 and in fp32
            # (bench/README.md); before any copy of the policy
            self.policy.to(memory_format=torch.channels_last)
        ctx = PreferenceContext(
            spec=self.spec, env_cfg=cfg.env, policy=self.policy, device=self.device,
            gamma=cfg.algo.gamma, demos=cfg.demos, seed=cfg.seed,
        )  # fmt: skip
        self.preferences: dict[str, Preference] = {
            name: build_preference(name, pref_cfg, ctx).to(self.device)
            for name, pref_cfg in cfg.preferences.items()
        }
        self.multipliers = self._multipliers({k: p.threshold for k, p in self.preferences.items()})
        # the policy's optimiser: the policy and the heads the preferences train with it
        params = list(self.policy.parameters())
        for pref in self.preferences.values():
            params += pref.trained_with_policy()
        self.params = params
        # fused: one kernel over all parameters; measured faster than foreach and than a
        # hand-written single-tensor loop (bench/README.md)
        self.optimizer = torch.optim.Adam(params, lr=cfg.algo.lr, eps=cfg.algo.adam_eps,
                                          fused=True)  # fmt: skip
        self.eval_generator = self.seeds.generator("eval_actions")
        torch.manual_seed(self.seeds.one("actions"))  # networks built: the sampling's own stream
        self.autocast = self._autocast(self.precision)
        self.env_steps = 0
        self.updates = 0
        self.eval_seeded = False  # the test env is seeded at its first reset only
        # tracking (mpac.tracking): called with each update's scalars when a tracker wants them
        self.on_update: Callable[[dict[str, float], int], None] | None = None
        self.obs = self.env.reset(seeds=self.seeds.many("train_envs", cfg.env.num_envs))

    def _multipliers(self, thresholds: dict[str, float]) -> Multipliers:
        """The paper's projected SGD, or with ``algo.multiplier=pid`` a PID controller whose
        integral is that SGD at its own rate (a config holds ``algo.multiplier`` only where it
        picks pid)."""
        algo = self.cfg.algo
        if algo.get("multiplier", "sgd") == "pid":
            gains = algo.pid
            return PIDLagrangeMultipliers(thresholds, kp=gains.kp, ki=gains.ki, kd=gains.kd,
                                          ema=gains.ema, setpoint=gains.setpoint,
                                          init=algo.lambda_init,
                                          lambda_max=gains.get("lambda_max"))  # fmt: skip
        return LagrangeMultipliers(thresholds, lr=algo.lambda_lr, init=algo.lambda_init)

    def _autocast(self, precision: str) -> contextlib.AbstractContextManager:
        if precision == "bf16":
            return torch.autocast(self.device.type, dtype=torch.bfloat16)
        return contextlib.nullcontext()

    # -- experience -------------------------------------------------------------------------
    @torch.no_grad()
    def collect(self, stats: EpochStats) -> Rollout:
        """T steps of every env, gathered in NumPy buffers (a NumPy row copy costs ~1 us, a
        torch indexing op ~5 us) and handed over as tensors once; acting in inference mode.
        The env decides the order of acting and stepping (:func:`mpac.envs.run_steps`)."""
        T, N = self.hp.n_steps, self.hp.num_envs
        obs = np.empty((T, N, *self.spec.obs_shape), dtype=self.spec.obs_dtype)
        self._buffers = {
            "obs": obs, "final_obs": np.zeros_like(obs),
            "actions": np.empty((T, N), dtype=np.int64),
            "rewards": np.empty((T, N), dtype=np.float32),
            "terminated": np.empty((T, N), dtype=np.bool_),
            "truncated": np.empty((T, N), dtype=np.bool_),
            "final_values": torch.zeros((T, N)),
        }  # fmt: skip
        self.obs = run_steps(self.env, self.obs, T, self._act,
                             lambda t, part, step: self._record(t, part, step, stats))  # fmt: skip
        self.env_steps += T * N
        b, dev = self._buffers, self.device
        return Rollout(
            torch.from_numpy(obs).to(dev), torch.from_numpy(b["actions"]).to(dev),
            (torch.from_numpy(b["rewards"]) * self.hp.reward_scale).to(dev),
            torch.from_numpy(b["terminated"]).to(dev), torch.from_numpy(b["truncated"]).to(dev),
            torch.from_numpy(b["final_obs"]).to(dev), b["final_values"].to(dev),
            torch.from_numpy(self.obs).to(dev),
        )  # fmt: skip

    def _act(self, t: int, part: slice, obs: np.ndarray) -> np.ndarray:
        """Store step ``t``'s observations ``obs`` of the envs ``part`` and sample their
        actions."""
        self._buffers["obs"][t, part] = obs
        obs = self._buffers["obs"][t, part]  # acting on the stored copy, in the buffer's dtype
        with torch.inference_mode(), self.autocast:
            logits = self.policy.logits(torch.from_numpy(obs).to(self.device)).float()
            action = torch.multinomial(logits.softmax(-1), 1)[:, 0].cpu().numpy()
        self._buffers["actions"][t, part] = action
        return action

    def _record(self, t: int, part: slice, step: StepResult, stats: EpochStats) -> None:
        """Store step ``t`` of the envs ``part``; bootstrap the value of truncated episodes."""
        b = self._buffers
        b["rewards"][t, part] = step.reward
        b["terminated"][t, part] = step.terminated
        b["truncated"][t, part] = step.truncated
        ended = step.terminated | step.truncated
        if ended.any():
            b["final_obs"][t, part][ended] = step.final_obs[ended]
        cut = step.truncated & ~step.terminated
        if cut.any():
            cut_obs = torch.from_numpy(step.final_obs[cut]).to(self.device)
            with torch.inference_mode(), self.autocast:
                value = self.policy(cut_obs).value.float().cpu()
            b["final_values"][t, part][torch.from_numpy(cut)] = value
        stats.train_returns.extend(step.episode_returns)

    # -- one update -------------------------------------------------------------------------
    def update(self, batch: Rollout, stats: EpochStats) -> None:
        algo = self.hp
        for name, pref in self.preferences.items():
            for key, value in pref.prepare(batch).items():
                stats.extra[f"{key}/{name}"] = value
        with torch.no_grad(), self.autocast:
            last_values = self.policy(batch.last_obs).value.float()
        returns = nstep_returns(
            batch.rewards, batch.terminated, batch.truncated, batch.final_values, last_values,
            algo.gamma,
        ).flatten()  # fmt: skip
        with self.autocast:
            out = self.policy(batch.flat_obs)
            out.logits, out.value = out.logits.float(), out.value.float()
            base = a2c_loss(out, batch.flat_actions, returns, algo.entropy_coef, algo.value_coef)
            violations = {k: p.violation(batch, out) for k, p in self.preferences.items()}
            loss = mpac_loss(base.total, violations, self.multipliers.values,
                             self.multipliers.thresholds)  # fmt: skip
            terms = {"policy loss": base.policy, "value loss": base.value, "entropy": base.entropy}
            terms.update({f"violation/{k}": d.mean() for k, d in violations.items()})
            for name, pref in self.preferences.items():
                aux = pref.auxiliary_loss(batch, out)
                if aux is not None:
                    loss = loss + aux
                    terms[f"auxiliary loss/{name}"] = aux
        self._check_finite(terms)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        grad_norm = torch.nn.utils.clip_grad_norm_(self.params, algo.max_grad_norm)
        self._check_finite({"gradient norm": grad_norm})
        self.optimizer.step()
        mean_violations = {k: float(d.detach().mean()) for k, d in violations.items()}
        self.multipliers.ascend(mean_violations)
        if not all(math.isfinite(v) for v in self.multipliers.values.values()):
            self._check_finite({f"lambda/{k}": torch.tensor(v)
                                for k, v in self.multipliers.values.items()})  # fmt: skip
        for pref in self.preferences.values():
            pref.after_update(self.policy)
        self.updates += 1
        stats.updates += 1
        for k, d in mean_violations.items():
            stats.add(k, d, stats.violation_sum)
        losses = {"policy": float(base.policy.detach()), "value": float(base.value.detach()),
                  "entropy": float(base.entropy.detach())}  # fmt: skip
        for key, value in losses.items():
            stats.add(key, value, stats.loss_sums)
        if self.on_update is not None:  # tracking: floats already read above, so cheap
            self.on_update(update_scalars(losses, mean_violations, self.multipliers.values),
                           self.env_steps)  # fmt: skip

    def _check_finite(self, terms: dict[str, torch.Tensor]) -> None:
        """Raise NonFiniteError naming the first NaN or infinite term (one sync for all)."""
        values = torch.stack([t.detach().float().reshape(()) for t in terms.values()])
        if bool(torch.isfinite(values).all()):
            return
        bad = next(k for k, v in zip(terms, values, strict=True) if not torch.isfinite(v))
        raise NonFiniteError(
            f"non-finite {bad} at update {self.updates + 1} (env step {self.env_steps})"
        )

    # -- an epoch, and what the metrics row adds ----------------------------------------------
    def train_epoch(self, stats: EpochStats, advance: Callable[[int], None]) -> None:
        for _ in range(self.cfg.budget.steps_per_epoch // self.hp.n_steps):
            self.update(self.collect(stats), stats)
            advance(self.hp.n_steps * self.hp.num_envs)

    def preference_columns(self, stats: EpochStats) -> dict[str, float]:
        row = {}
        for k in self.preferences:
            row[f"lambda/{k}"] = self.multipliers.values[k]
            total = stats.violation_sum.get(k)
            row[f"violation/{k}"] = total / stats.updates if stats.updates else float("nan")
            row[f"threshold/{k}"] = self.multipliers.thresholds[k]
            row.update(self.multipliers.columns(k))
        return row

    # -- state, for checkpoints ---------------------------------------------------------------
    def state_dict(self) -> dict:
        """Everything needed to continue this run: networks, optimisers, multipliers, the
        preferences' own state, RNG states, counters and, where the env allows, env state."""
        return {
            "meta": {
                "env": self.cfg.env.name,
                "env_id": self.spec.env_id,
                "network": self.cfg.env.network,
                "obs_shape": list(self.spec.obs_shape),
                "n_actions": self.spec.n_actions,
                "shared_trunk": self.cfg.env.shared_trunk,
                "seed": self.cfg.seed,
                "precision": self.precision,
            },  # fmt: skip
            "policy": self.policy.state_dict(),
            "preferences": {k: p.state_dict() for k, p in self.preferences.items()},
            "preference_training": {k: p.training_state() for k, p in self.preferences.items()},
            "multipliers": self.multipliers.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "env_steps": self.env_steps,
            "updates": self.updates,
            "eval_seeded": self.eval_seeded,
            "rng": rng_states(self.eval_generator),
            "env_state": self.env.get_state(),
            "eval_env_state": self.eval_env.get_state(),
            "obs": self.obs,
        }

    def final_policy(self) -> dict:
        state = self.state_dict()
        return {k: state[k] for k in ("meta", "policy", "preferences", "multipliers")}

    def load_state_dict(self, state: dict, epoch: int) -> bool:
        """Continue from ``state``; returns whether the envs were restored exactly.

        Where the env cannot be snapshotted (ALE), the training envs are re-seeded with seeds
        that depend on the epoch, and the test env restarts from its ``eval_envs`` seeds at the
        next evaluation (``eval_seeded = False``): the resumed run is then a statistically
        equivalent continuation, not an identical one."""
        # the precision the run started in, whatever this machine would pick
        precision = state["meta"].get("precision", self.precision)
        if precision != self.precision:
            self.precision, self.autocast = precision, self._autocast(precision)
        self.policy.load_state_dict(state["policy"])
        for k, pref in self.preferences.items():
            pref.load_state_dict(state["preferences"][k])
            pref.load_training_state(state["preference_training"][k])
        self.multipliers.load_state_dict(state["multipliers"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.env_steps, self.updates = state["env_steps"], state["updates"]
        load_rng_states(state["rng"], self.eval_generator)
        exact = state["env_state"] is not None and state["eval_env_state"] is not None
        if exact:
            self.env.set_state(state["env_state"])
            self.eval_env.set_state(state["eval_env_state"])
            self.obs = state["obs"]
            self.eval_seeded = state["eval_seeded"]
        else:
            n = self.cfg.env.num_envs
            self.obs = self.env.reset(self.seeds.many("resume_train_envs", n, start=epoch * n))
            self.eval_seeded = False
        return exact
