"""The run configuration: composed by Hydra from ``mpac/conf``, then checked against a schema.

Everything is validated here, before a run directory exists: unknown keys, types, the env, the
preferences and their knobs. A problem raises :class:`ConfigError` with a one-line message.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, ClassVar

import torch
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException, MissingConfigException
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from mpac.conf import group_names
from mpac.envs import ENV_KINDS
from mpac.errors import ConfigError
from mpac.learners import PEERS
from mpac.preferences import REGISTRY, preference_config
from mpac.runio import folder_problem
from mpac.seeding import MAX_SEED, STREAMS
from mpac.tracking import INSTALL, LOGGERS, missing_package


class Scale(StrEnum):
    smoke = "smoke"
    small = "small"
    medium = "medium"  # ALE: 1M agent steps, where A2C first learns Seaquest and Ms. Pac-Man
    paper = "paper"


@dataclass
class Budget:
    epochs: int = MISSING
    steps_per_epoch: int = MISSING
    eval_episodes: int = MISSING
    eval_max_steps: int = MISSING


@dataclass
class Hparams:
    lr: float = MISSING
    entropy_coef: float = MISSING
    entropy_threshold: float = MISSING
    reward_scale: float = 1.0


@dataclass
class EnvConfig:
    name: str = MISSING
    id: str = MISSING
    kind: str = MISSING
    network: str = MISSING
    num_envs: int = MISSING
    hparams: Hparams = field(default_factory=Hparams)
    budgets: dict[str, Budget] = field(default_factory=dict)
    torque_bins: int | None = None
    shared_trunk: bool = True
    # ALE: the training envs step in this many groups, each while the next one's actions are
    # computed (mpac.envs.atari); the same trajectories for any grouping
    env_groups: int = 1
    precision: str = "fp32"  # the run's default precision: auto | fp32 | bf16 (mpac.learner)


@dataclass
class AlgoConfig:
    name: str = MISSING
    n_steps: int = 5
    gamma: float = 0.99
    lr: float = MISSING
    adam_eps: float = 1e-5
    entropy_coef: float = MISSING
    value_coef: float = 0.5
    max_grad_norm: float = 0.5
    lambda_lr: float = 1e-4  # the SGD update's rate (the PID update's is algo.pid.ki)
    lambda_init: float = 0.0  # lambda's start; the PID update's integral's
    reward_scale: float = 1.0
    default_preferences: list[str] = field(default_factory=list)
    precision: str | None = None  # one the algo requires (SB3: fp32), else the env's
    # an epoch holds whole rollouts of n_steps (checked below); not so for PPOConfig
    epoch_holds_whole_rollouts: ClassVar[bool] = True


@dataclass
class PPOConfig(AlgoConfig):
    """PPO's settings beyond A2C's, by Stable-Baselines3's names (mpac/peers/sb3_ppo.py)."""

    n_epochs: int = MISSING  # passes over each rollout
    batch_size: int = MISSING  # the minibatch of each gradient step
    gae_lambda: float = MISSING
    clip_range: float = MISSING
    lr_schedule: str = MISSING  # one of SCHEDULES
    clip_range_schedule: str = MISSING
    normalize_advantage: bool = MISSING
    # the peer carries an unfinished rollout over into the next epoch
    epoch_holds_whole_rollouts: ClassVar[bool] = False


# constant, or linear: from the value to 0 at the end of the budget (rl-baselines3-zoo's lin_)
SCHEDULES = ("constant", "linear")
ALGO_SCHEMAS: dict[str, type[AlgoConfig]] = {"sb3_ppo": PPOConfig}  # the others: AlgoConfig


@dataclass
class PIDGains:
    """The PID update's gains and setpoint; paper/CHOICES.md, "The PID multiplier update",
    says why these."""

    kp: float = 250.0  # lambda per unit of smoothed violation
    ki: float = 1e-2  # the integral's rate (the paper's SGD update has 1e-4: algo.lambda_lr)
    kd: float = 0.0  # lambda per unit of the smoothed violation's rise in one update
    ema: float = 0.99  # the smoothed violation's weight on its past, per update
    setpoint: float = 0.9  # where the controller holds the violation, as a share of its threshold


@dataclass
class MultiplierConfig:
    """``algo.multiplier`` (sgd: the paper's update, :class:`mpac.objective.LagrangeMultipliers`;
    pid: :class:`mpac.objective.PIDLagrangeMultipliers`) and ``algo.pid``, its gains."""

    multiplier: str = "sgd"
    pid: PIDGains = field(default_factory=PIDGains)


@dataclass
class PIDAlgoConfig(MultiplierConfig, AlgoConfig):
    """The algo of a run that picks the PID update: only such a run's config holds the keys, so
    that an SGD run's config, and its hash, stay those of the runs made before the option."""


@dataclass
class CappedPIDGains(PIDGains):
    """The PID gains with a ceiling on lambda: only a run that sets ``algo.pid.lambda_max``
    holds the key, so that an uncapped PID run's config, and its hash, stay as they were."""

    # the largest lambda (and integral) the controller gives a preference: {gail: 1.0}, say
    lambda_max: dict[str, float] = field(default_factory=dict)


@dataclass
class CappedPIDAlgoConfig(PIDAlgoConfig):
    pid: CappedPIDGains = field(default_factory=CappedPIDGains)


@dataclass
class EvalConfig:
    greedy: bool = False


@dataclass
class TrainConfig:
    env: EnvConfig = field(default_factory=EnvConfig)
    algo: AlgoConfig = field(default_factory=AlgoConfig)
    preferences: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    scale: Scale = Scale.small
    budget: Budget = field(default_factory=Budget)
    run_dir: str = MISSING
    device: str = "auto"
    threads: int = 1
    precision: str = "fp32"
    eval: EvalConfig = field(default_factory=EvalConfig)
    demos: str | None = None
    progress: str = "auto"
    logger: list[str] = field(default_factory=lambda: ["csv"])


MULTIPLIERS = ("sgd", "pid")  # algo.multiplier (MultiplierConfig)
ALGOS = group_names("algo")  # mpac/conf/algo/<name>.yaml; sb3_*: SB3's (mpac.learners.PEERS)
NO_PREFERENCES = ("a2c", *PEERS)  # another library's algorithm knows nothing of our preferences
CHOICES = {"device": ("auto", "cpu", "cuda"), "precision": ("auto", "fp32", "bf16"),
           "progress": ("auto", "bar", "log", "none")}  # fmt: skip


def _one_line(exc: BaseException) -> str:
    """The first line of an exception's message, with the key OmegaConf names, if any."""
    if isinstance(exc, MissingConfigException):
        text = str(exc)
        options = [ln.strip() for ln in text.splitlines() if ln.startswith("\t")]
        options = [o for o in options if "provider=" not in o]
        head = text.splitlines()[0].removeprefix("In 'config': ")
        known = [o for o in options if not o.startswith("_")]
        return f"{head}; available: {', '.join(known)}" if known else head
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    message = lines[0] if lines else type(exc).__name__
    key = getattr(exc, "full_key", None)
    if key and key not in message:
        message += f" (key: {key})"
    cause = exc.__cause__
    if cause is not None and not isinstance(exc, OmegaConfBaseException):
        message += f": {_one_line(cause)}"
    return message


def _compose(overrides: list[str]) -> DictConfig:
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module="mpac.conf", version_base="1.3"):
            return compose(config_name="config", overrides=overrides)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        raise ConfigError(_one_line(exc)) from exc
    finally:
        GlobalHydra.instance().clear()


def compose_config(overrides: list[str]) -> DictConfig:
    """Compose the config from command-line overrides and validate it. Raises ConfigError.

    Without a ``preferences=[...]`` override the algo's ``default_preferences`` are used (M-PAC:
    entropy + conserve, as in Table 1; A2C: none); without a ``precision=`` override, the algo's
    ``precision`` if it sets one (SB3: fp32, it has no autocast), else the env's.
    """
    # no algo file sets the multiplier update's keys (MultiplierConfig): Hydra adds them
    overrides = [f"++{o}" if re.match(r"^algo\.(multiplier|pid\.[\w.]+)=", o) else o
                 for o in overrides]  # fmt: skip
    for override in overrides:
        chosen = re.match(r"^[+~]*preferences=\[?([^\]]*)\]?$", override)
        unknown = [p for p in (chosen.group(1).split(",") if chosen else []) if p.strip()]
        named = [p.strip() for p in unknown]
        unknown = [p for p in named if p not in REGISTRY]
        if unknown:
            known = ", ".join(sorted(REGISTRY))
            raise ConfigError(f"unknown preference {unknown[0]!r}; known: {known}")
        # Hydra would merge a twice-named preference into one, silently
        twice = [p for i, p in enumerate(named) if p in named[:i]]
        if twice:
            raise ConfigError(f"preferences lists {twice[0]} twice")
    given = {key for key in ("preferences", "precision")
             if any(re.match(rf"^[+~]*{key}=", o) for o in overrides)}  # fmt: skip
    if given != {"preferences", "precision"}:
        algo = _compose([o for o in overrides if re.match(r"^[+~]*algo=", o)]).algo
        if "preferences" not in given:
            defaults = algo.get("default_preferences", [])
            overrides.insert(0, f"preferences=[{','.join(defaults)}]")
        if "precision" not in given and algo.get("precision"):
            overrides.append(f"precision={algo.precision}")
    return validate(_compose(overrides))


def validate(cfg: DictConfig) -> DictConfig:
    """Check a composed config against the schema and the rules no schema can say."""
    try:
        scale = str(cfg.scale)
        if scale not in cfg.env.budgets:
            known = ", ".join(cfg.env.budgets)
            raise ConfigError(
                f"scale {scale!r} has no budget for env {cfg.env.name}; known: {known}"
            )
        resolved = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
        if isinstance(resolved.get("logger"), str):  # logger=tensorboard: a list of one
            resolved.logger = [resolved.logger]
        # the multiplier update's keys, checked apart and kept in the run's config only where
        # it picks the PID update (PIDAlgoConfig)
        given = {k: resolved.algo.pop(k) for k in ("multiplier", "pid") if k in resolved.algo}
        gains = given.get("pid")
        cap = gains.pop("lambda_max", None) if isinstance(gains, DictConfig) else None
        update = OmegaConf.merge({"algo": OmegaConf.structured(MultiplierConfig)},
                                 {"algo": given}).algo  # fmt: skip
        schema = OmegaConf.structured(TrainConfig)
        algo_schema = ALGO_SCHEMAS.get(OmegaConf.select(resolved, "algo.name"), AlgoConfig)
        if cap is not None and update.multiplier == "sgd":
            raise ConfigError("algo.pid.lambda_max caps the PID update's lambda, which "
                              "algo.multiplier=sgd does not have; add algo.multiplier=pid")
        if update.multiplier != "sgd":
            algo_schema = PIDAlgoConfig if cap is None else CappedPIDAlgoConfig
            resolved.algo.update(OmegaConf.to_container(update))
            if cap is not None:
                resolved.algo.pid.lambda_max = cap
        schema.algo = OmegaConf.structured(algo_schema)
        checked = OmegaConf.merge(schema, resolved)
    except ConfigError:
        raise
    except (OmegaConfBaseException, ValueError) as exc:
        raise ConfigError(_one_line(exc)) from exc

    def fail(message: str) -> None:
        raise ConfigError(message)

    if checked.env.kind not in ENV_KINDS:
        fail(f"env.kind must be one of {', '.join(ENV_KINDS)}, got {checked.env.kind!r}")
    if checked.algo.name not in ALGOS:
        fail(f"algo.name must be one of {', '.join(ALGOS)}, got {checked.algo.name!r}")
    for key, allowed in CHOICES.items():
        if checked[key] not in allowed:
            fail(f"{key} must be one of {', '.join(allowed)}, got {checked[key]!r}")
    if checked.device == "cuda" and not torch.cuda.is_available():
        fail("device=cuda but torch sees no CUDA device; use device=cpu or device=auto")
    bins = checked.env.torque_bins
    if bins is not None and not checked.env.id.startswith("Pendulum"):
        fail(f"env.torque_bins discretises Pendulum's torque; env {checked.env.name} has "
             f"discrete actions already")  # fmt: skip
    if bins is not None and bins < 2:
        fail(f"env.torque_bins must be at least 2, got {bins}")
    if not 0 <= checked.seed <= MAX_SEED:  # the seeds mpac.seeding keeps apart
        fail(f"seed must be in 0..{MAX_SEED}, got {checked.seed}")
    for i, name in enumerate(checked.logger):
        if name not in LOGGERS:
            fail(f"unknown logger {name!r}; known: {', '.join(LOGGERS)}")
        if name in checked.logger[:i]:
            fail(f"logger lists {name} twice")
        if missing := missing_package(name):
            fail(f"logger={name} needs {missing}, which is not installed: {INSTALL}")
    positive = {
        "budget.epochs": checked.budget.epochs,
        "budget.steps_per_epoch": checked.budget.steps_per_epoch,
        "budget.eval_episodes": checked.budget.eval_episodes,
        "budget.eval_max_steps": checked.budget.eval_max_steps,
        "env.num_envs": checked.env.num_envs,
        "algo.n_steps": checked.algo.n_steps,
        "threads": checked.threads,
    }
    for key, value in positive.items():
        if value <= 0:
            fail(f"{key} must be > 0, got {value}")
    # each env and evaluation episode takes a seed of its own stream (mpac.seeding), and an ALE
    # run re-seeds its envs at a resume from one more (its emulators cannot be snapshotted)
    drawn = {"env.num_envs": ("train_envs", checked.env.num_envs),
             "budget.eval_episodes": ("eval_envs", checked.budget.eval_episodes)}  # fmt: skip
    for key, (stream, value) in drawn.items():
        if value > STREAMS[stream][1]:
            fail(f"{key} must be at most {STREAMS[stream][1]} (the seeds of its stream), "
                 f"got {value}")  # fmt: skip
    resumable = STREAMS["resume_train_envs"][1]
    if checked.env.kind == "atari" and checked.budget.epochs * checked.env.num_envs > resumable:
        fail(f"budget.epochs x env.num_envs must be at most {resumable} on ALE (the seeds a "
             f"resume re-seeds its envs from), got {checked.budget.epochs} x "
             f"{checked.env.num_envs}")  # fmt: skip
    whole = algo_schema.epoch_holds_whole_rollouts
    if whole and checked.budget.steps_per_epoch % checked.algo.n_steps:
        fail(
            f"budget.steps_per_epoch ({checked.budget.steps_per_epoch}) must be a multiple of "
            f"algo.n_steps ({checked.algo.n_steps})"
        )
    for key, value in checked.algo.items():
        if isinstance(value, float) and not math.isfinite(value):
            fail(f"algo.{key} must be finite, got {value}")
    for key in ("lr", "adam_eps", "lambda_lr", "reward_scale"):
        if not checked.algo[key] > 0:
            fail(f"algo.{key} must be > 0, got {checked.algo[key]}")
    for key in ("entropy_coef", "value_coef", "max_grad_norm", "lambda_init"):
        if not checked.algo[key] >= 0:
            fail(f"algo.{key} must be >= 0, got {checked.algo[key]}")
    if not 0 < checked.algo.gamma <= 1:
        fail(f"algo.gamma must be in (0, 1], got {checked.algo.gamma}")
    if update.multiplier not in MULTIPLIERS:
        fail(f"algo.multiplier must be one of {', '.join(MULTIPLIERS)}, got "
             f"{update.multiplier!r}")  # fmt: skip
    for key, value in update.pid.items():
        if not math.isfinite(value):
            fail(f"algo.pid.{key} must be finite, got {value}")
        if not value >= 0:
            fail(f"algo.pid.{key} must be >= 0, got {value}")
    if not update.pid.ema < 1:
        fail(f"algo.pid.ema must be in [0, 1), got {update.pid.ema}")
    if not 0 < update.pid.setpoint <= 1:
        fail(f"algo.pid.setpoint must be in (0, 1], got {update.pid.setpoint}")
    for name, cap in OmegaConf.select(checked, "algo.pid.lambda_max", default={}).items():
        if name not in checked.preferences:
            fail(f"algo.pid.lambda_max.{name} caps a preference this run does not have "
                 f"(preferences: {', '.join(checked.preferences)})")  # fmt: skip
        if not cap > 0:
            fail(f"algo.pid.lambda_max.{name} must be > 0, got {cap}")
    if update.multiplier == "sgd" and update.pid != OmegaConf.structured(PIDGains):
        fail("algo.pid sets the PID update's gains, which algo.multiplier=sgd does not read; "
             "add algo.multiplier=pid")  # fmt: skip
    if update.multiplier != "sgd" and checked.algo.name in NO_PREFERENCES:
        fail(f"algo.multiplier={update.multiplier} updates M-PAC's multipliers; "
             f"algo={checked.algo.name} has none")  # fmt: skip
    if checked.algo.name in NO_PREFERENCES and len(checked.preferences):
        fail(f"algo={checked.algo.name} takes no preferences (got "
             f"{', '.join(checked.preferences)}); use algo=mpac")  # fmt: skip
    required = checked.algo.precision
    if required and checked.precision not in (required, "auto"):
        fail(f"algo={checked.algo.name} trains in {required} only (its library has no autocast), "
             f"got precision={checked.precision}")  # fmt: skip
    if issubclass(algo_schema, PPOConfig):
        _check_ppo(checked.algo, fail)
    if checked.algo.name == "mpac" and not len(checked.preferences):
        fail("algo=mpac needs at least one preference, e.g. preferences=[entropy,conserve]")
    for name, pref_cfg in checked.preferences.items():
        try:
            preference_config(name, pref_cfg)
        except (OmegaConfBaseException, ValueError) as exc:
            raise ConfigError(f"preferences.{name}: {_one_line(exc)}") from exc
    problem = folder_problem(checked.run_dir)
    if problem:
        fail(f"run_dir {checked.run_dir} {problem}")
    OmegaConf.set_readonly(checked, True)
    return checked


def _check_ppo(algo: DictConfig, fail: Callable[[str], None]) -> None:
    """PPO's own settings, each where Stable-Baselines3 would fail or compute nonsense."""
    if algo.n_epochs <= 0:
        fail(f"algo.n_epochs must be > 0, got {algo.n_epochs}")
    if algo.batch_size <= 1:  # SB3 normalises advantages over a minibatch
        fail(f"algo.batch_size must be > 1, got {algo.batch_size}")
    if not 0 <= algo.gae_lambda <= 1:
        fail(f"algo.gae_lambda must be in [0, 1], got {algo.gae_lambda}")
    if not algo.clip_range > 0:
        fail(f"algo.clip_range must be > 0, got {algo.clip_range}")
    for key in ("lr_schedule", "clip_range_schedule"):
        if algo[key] not in SCHEDULES:
            fail(f"algo.{key} must be one of {', '.join(SCHEDULES)}, got {algo[key]!r}")


def config_hash(cfg: DictConfig, ignore_seed: bool = False) -> str:
    """A short hash of what determines a run's result (not where it is written or shown).

    With ``ignore_seed`` it identifies a variant: the seeds of one table cell must share it."""
    import hashlib

    data = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    # where and how, not what: precision is how a machine executes a run (mpac.learner)
    shown = ("run_dir", "progress", "threads", "device", "logger", "precision")
    for key in (*shown, *(("seed",) if ignore_seed else ())):
        data.pop(key, None)
    for group in ("env", "algo"):
        if isinstance(data.get(group), dict):
            data[group].pop("precision", None)
    text = OmegaConf.to_yaml(OmegaConf.create(data))
    return hashlib.sha256(text.encode()).hexdigest()[:12]
