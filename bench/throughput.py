"""Training throughput, side by side: our A2C / M-PAC, Stable-Baselines3 A2C, and the floors.

    python -m bench.throughput [--repeats 3] [--seconds 6] [--threads 1] [--envs pong,pendulum]
                               [--num-envs N] [--isa AVX2]

For each env (pong: 16 envs and the Nature CNN; pendulum: 8 envs and the 2x512 MLP) one process
builds every row, warms each up, then measures them round-robin (``--repeats`` rounds, the order
rotated each round) so that the other load on the machine falls on all rows alike. A measurement
times a fixed number of updates (n_steps x num_envs env steps each; calibrated in the warm-up to
last about ``--seconds``), never evaluation. Rows:

- ``ours/a2c`` (the default, ``precision=auto``: bf16 on the CNN where the CPU computes it
  natively, fp32 elsewhere), ``ours/mpac-ec`` (entropy + conserve), ``ours/mpac-all`` (entropy,
  conserve, reference, gail; on a synthetic demonstration file of random play: content does not
  change the cost), ``ours/a2c-fp32`` and ``ours/a2c-bf16`` (each precision forced):
  :class:`mpac.trainer.Trainer`'s ``collect`` + ``update``;
- named switches: ``ours/a2c-fp32-nchw`` (Pong: fp32 with the CNN's weights in the NCHW layout;
  the default is channels-last in either precision), ``ours/a2c-bf16-fp32-acting`` (Pong: a bf16
  run acting in fp32, the update in bf16; the default acts in the run's precision),
  ``ours/a2c-overlap`` (``env.env_groups=2``: half of the envs step while the other half's
  actions are computed; off by default),
  ``ours/a2c-foreach-adam`` (torch's foreach Adam for the default fused one);
- ``pong@AVX2`` (``--isa``): Pong's ours and SB3-as-a-user rows again in a process whose oneDNN
  is held to AVX2 (``ONEDNN_MAX_CPU_ISA``), as on a CPU without native bf16, on any machine;
- ``ours/a2c@<tag>`` (``--baseline``, default ``pre-round``): the trainer of that git tag, checked
  out with ``git worktree`` (a tag that cannot be checked out or imported stops the benchmark), on
  one group of envs as it was;
- ``sb3/a2c``: Stable-Baselines3 A2C, same envs, network and optimiser (:mod:`bench.sb3_side`);
- ``sb3/a2c-user``: Stable-Baselines3 A2C as a user runs it: its defaults, ``make_atari_env`` +
  ``DummyVecEnv`` + ``VecFrameStack(4)`` with 16 envs and ``CnnPolicy`` (Pong), or
  ``make_vec_env`` of 8 continuous Pendulums and a 2x512 ``MlpPolicy``;
- ``floor/env`` (our env adapter stepped with random actions), ``floor/act`` (a forward pass and
  a sampled action per step), ``floor/update`` (the A2C update on one batch: the bootstrap value of
  the last observations, forward + backward, gradient clip, the trainer's Adam) and
  ``floor/sum``, the sum of the three for one update's worth of steps: the fastest this
  configuration can train here;
  ``floor/update-bf16`` (and ``-bf16-cl``, channels-last, for the CNN) with ``floor/sum-bf16``;
  ``floor/update-mpac-ec`` / ``-mpac-all``: M-PAC's whole update (the preferences' forward passes,
  the discriminator's step, the BC head) on one fixed batch, with ``floor/sum-mpac-*``: the floor
  the M-PAC rows are compared with;
- ``raw/env``: the env without our adapter (``ale_py.AtariVectorEnv`` / the gymnasium envs in a
  loop, which our Pendulum adapter replaces by arrays).

Ratios are formed within each round (side by side) and their median reported: ``vs_sb3`` (steps/s
over SB3 A2C's on the same settings), ``vs_sb3_user`` (over ``sb3/a2c-user``'s), ``cost_vs_a2c``
(time per step over our A2C's of the same build) and ``vs_floor``
(steps/s over the matching floor's). Results go to ``results/bench/throughput.{csv,md,json}``, and
each env's also to ``throughput_<env>.*`` (so a run of one env leaves the other's in place).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from types import ModuleType
from typing import NoReturn

import numpy as np
import torch

from mpac.config import ConfigError, compose_config
from mpac.envs import make_eval_env, make_train_env
from mpac.networks import ActorCritic
from mpac.objective import a2c_loss
from mpac.runio import folder_problem, native_bf16

ROOT = Path(__file__).resolve().parent.parent
BASELINE_TAG = "pre-round"  # the commit before the throughput speed-ups
# Tags do not travel with a plain clone (CI's), so the default tag's commit stands in for it.
KNOWN_REFS = {BASELINE_TAG: "689363c8a2e950ee43eda1586e924b72286f963c"}
ENVS = ("pong", "pendulum")
DEMO_TRANSITIONS = 512

# name -> (columns of the table); the test checks every one is there.
RATIOS = ("vs_sb3", "vs_sb3_user", "cost_vs_a2c", "vs_floor")
COLUMNS = ("env", "row", "sps", "sps_min", "sps_max", "ms_per_update", "cpu_sps", "updates",
           "repeats", *RATIOS, *(f"{r}_cpu" for r in RATIOS))  # fmt: skip


@dataclass
class Row:
    """One thing to time: ``run(k)`` does k updates' worth of work (k * steps env steps)."""

    name: str
    run: Callable[[int], None]
    steps: int  # env steps per update
    baseline: str | None = None  # the a2c row a cost_vs_a2c is taken against
    floor: str | None = None  # the floor row a vs_floor is taken against
    sb3: bool = False  # has a vs_sb3
    updates: int = 0  # per measurement, set by the warm-up
    times: list[float] = field(default_factory=list)  # seconds per update, one per round
    cpu: list[float] = field(default_factory=list)  # CPU seconds (all threads) per update


# -- our side ---------------------------------------------------------------------------------


def base_overrides(env: str, threads: int, num_envs: int | None = None) -> list[str]:
    """``num_envs``: other than the env's own (16 on Pong, 8 on Pendulum), for a quick check."""
    envs = [f"env.num_envs={num_envs}"] if num_envs else []
    return [f"env={env}", f"threads={threads}", "device=cpu", "scale=smoke", "seed=0",
            "run_dir=/tmp/mpac-bench-unused", "progress=none", *envs]  # fmt: skip


def make_demo_file(env: str, out: Path, transitions: int = DEMO_TRANSITIONS) -> Path:
    """A demonstration file of uniform random play, the format ``mpac.demos`` writes."""
    from mpac.demos import make_demos, save_demos

    cfg = compose_config([*base_overrides(env, 1), "algo=a2c"])
    vec = make_eval_env(cfg.env, 1, num_threads=1)
    rng = np.random.default_rng(0)
    obs = vec.reset(seeds=[0])
    rows: dict[str, list] = {k: [] for k in ("obs", "actions", "rewards", "terminated", "ends")}
    for _ in range(transitions):
        action = rng.integers(vec.spec.n_actions, size=1)
        step = vec.step(action)
        rows["obs"].append(obs[0].copy())
        rows["actions"].append(int(action[0]))
        rows["rewards"].append(float(step.reward[0]))
        rows["terminated"].append(bool(step.terminated[0]))
        rows["ends"].append(bool(step.episode_done[0]))
        obs = step.obs
    vec.close()
    demos = make_demos(
        np.stack(rows["obs"]), np.asarray(rows["actions"]), np.asarray(rows["rewards"]),
        np.asarray(rows["terminated"]), np.asarray(rows["ends"]), env=cfg.env.name,
        spec=vec.spec, source={"kind": "random", "note": "bench: synthetic"}, seed=0,
    )  # fmt: skip
    save_demos(demos, out)
    return out


class BaselineError(RuntimeError):
    """A baseline tag that cannot be checked out."""


def baseline_trainer(tag: str, checkout: Path) -> ModuleType:
    """``mpac/trainer.py`` as of git tag ``tag``, from a ``git worktree`` at ``checkout`` (the
    rest of ``mpac`` is this tree's). Raises BaselineError if the tag cannot be checked out, and
    whatever importing it raises."""
    ref = tag
    verify = ["git", "-C", str(ROOT), "rev-parse", "--verify", "--quiet", f"{tag}^{{commit}}"]
    if tag in KNOWN_REFS and subprocess.run(verify, capture_output=True).returncode:
        ref = KNOWN_REFS[tag]
    result = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force",
                             str(checkout), ref], capture_output=True, text=True)  # fmt: skip
    if result.returncode:
        why = result.stderr.strip().splitlines()[-1:] or [f"git exited {result.returncode}"]
        raise BaselineError(f"--baseline {tag}: cannot check it out ({why[0]}); name another "
                            "tag, or --baseline '' for none")  # fmt: skip
    name = f"mpac_trainer_at_{tag.replace('-', '_')}"
    spec = importlib.util.spec_from_file_location(name, checkout / "mpac" / "trainer.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def remove_worktree(checkout: Path) -> None:
    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(checkout)],
                   capture_output=True)  # fmt: skip


def update_row(name: str, overrides: list[str]) -> Row:
    """M-PAC's whole update (the preferences' own models included) alone, on one fixed batch."""
    import mpac.trainer

    trainer = mpac.trainer.Trainer(compose_config(overrides))
    stats = mpac.trainer.EpochStats()
    batch = trainer.collect(stats)
    steps = trainer.cfg.algo.n_steps * trainer.cfg.env.num_envs

    def run(k: int) -> None:
        for _ in range(k):
            trainer.update(batch, stats)

    return Row(name, run, steps)


def trainer_row(name: str, trainer_module: ModuleType, overrides: list[str],
                tweak: Callable | None = None, **kw) -> Row:  # fmt: skip
    """Our collect + update; ``tweak(trainer)``, if given, switches a default off."""
    trainer = trainer_module.Trainer(compose_config(overrides))
    if kw.get("floor") == "floor/sum" and getattr(trainer, "precision", "fp32") == "bf16":
        kw["floor"] = "floor/sum-bf16"  # the floor of the precision it computes in
    if tweak is not None:
        tweak(trainer)
    stats = trainer_module.EpochStats()
    steps = trainer.cfg.algo.n_steps * trainer.cfg.env.num_envs

    def run(k: int) -> None:
        for _ in range(k):
            trainer.update(trainer.collect(stats), stats)
            stats.train_returns.clear()

    return Row(name, run, steps, **kw)


# -- SB3 --------------------------------------------------------------------------------------


def sb3_row(env: str, threads: int, num_envs: int | None = None) -> Row:
    from bench.sb3_side import make_sb3_a2c

    cfg = compose_config([*base_overrides(env, threads, num_envs), "algo=a2c"])
    model = make_sb3_a2c(cfg, make_train_env(cfg.env, num_threads=threads))
    steps = cfg.algo.n_steps * cfg.env.num_envs

    def run(k: int) -> None:
        model.learn(k * steps, reset_num_timesteps=model.num_timesteps == 0)

    return Row("sb3/a2c", run, steps, sb3=True)


def sb3_user_row(env: str, threads: int, num_envs: int | None = None) -> Row:
    """SB3 A2C as its documentation runs it: its own env wrappers and its default settings."""
    import ale_py
    import gymnasium as gym
    from stable_baselines3 import A2C
    from stable_baselines3.common.env_util import make_atari_env, make_vec_env
    from stable_baselines3.common.vec_env import VecFrameStack

    torch.set_num_threads(threads)
    if env == "pong":
        gym.register_envs(ale_py)
        atari = make_atari_env("PongNoFrameskip-v4", n_envs=num_envs or 16, seed=0)
        vec = VecFrameStack(atari, n_stack=4)
        model = A2C("CnnPolicy", vec, device="cpu", seed=0)
    else:
        vec = make_vec_env("Pendulum-v1", n_envs=num_envs or 8, seed=0)
        model = A2C("MlpPolicy", vec, device="cpu", seed=0,
                    policy_kwargs={"net_arch": [512, 512]})  # fmt: skip
    steps = model.n_steps * vec.num_envs

    def run(k: int) -> None:
        model.learn(k * steps, reset_num_timesteps=model.num_timesteps == 0)

    return Row("sb3/a2c-user", run, steps)


def foreach_adam(trainer) -> None:
    """The switch off torch's fused Adam: its foreach implementation, same settings."""
    group = trainer.optimizer.param_groups[0]
    trainer.optimizer = torch.optim.Adam(trainer.params, lr=group["lr"], eps=group["eps"],
                                         foreach=True)  # fmt: skip


def contiguous_cnn(trainer) -> None:
    """The switch off channels-last in fp32: the Nature CNN's weights in the NCHW layout."""
    for module in (trainer.policy, *trainer.preferences.values()):
        module.to(memory_format=torch.contiguous_format)
    group = trainer.optimizer.param_groups[0]  # Adam's state follows its parameters' layout
    trainer.optimizer = torch.optim.Adam(trainer.params, lr=group["lr"], eps=group["eps"],
                                         fused=True)  # fmt: skip


def fp32_acting(trainer) -> None:
    """The switch off bf16 acting: in a bf16 run, act (and bootstrap truncations) in fp32, on
    a contiguous copy of the policy synchronised before each collect, the update staying bf16."""
    acting = copy.deepcopy(trainer.policy).to(memory_format=torch.contiguous_format)
    collect = trainer.collect

    def collect_in_fp32(stats):
        acting.load_state_dict(trainer.policy.state_dict())
        policy, autocast = trainer.policy, trainer.autocast
        trainer.policy, trainer.autocast = acting, contextlib.nullcontext()
        try:
            return collect(stats)
        finally:
            trainer.policy, trainer.autocast = policy, autocast

    trainer.collect = collect_in_fp32


# -- floors -----------------------------------------------------------------------------------


def floor_rows(env: str, threads: int, num_envs: int | None = None) -> list[Row]:
    """Env stepping, acting and the update alone, for one update's worth of steps each."""
    cfg = compose_config([*base_overrides(env, threads, num_envs), "algo=a2c"])
    T, N = cfg.algo.n_steps, cfg.env.num_envs
    steps = T * N
    vec = make_train_env(cfg.env, num_threads=threads)
    spec = vec.spec
    rng = np.random.default_rng(0)
    first = vec.reset(seeds=list(range(N)))
    frames = [first]
    for _ in range(T):
        frames.append(vec.step(rng.integers(spec.n_actions, size=N)).obs)

    def env_run(k: int) -> None:
        for _ in range(k * T):
            vec.step(rng.integers(spec.n_actions, size=N))

    rows = [Row("floor/env", env_run, steps), raw_env_row(cfg, threads)]
    torch.manual_seed(0)
    policy = ActorCritic(cfg.env.network, spec.obs_shape, spec.n_actions)
    obs_now = torch.from_numpy(first)

    @torch.no_grad()
    def act_run(k: int) -> None:
        for _ in range(k * T):
            logits = policy.logits(obs_now).float()
            torch.multinomial(logits.softmax(-1), 1)

    rows.append(Row("floor/act", act_run, steps))
    batch = torch.from_numpy(np.stack(frames[:T])).flatten(0, 1)
    last = torch.from_numpy(frames[T])
    actions = torch.from_numpy(rng.integers(spec.n_actions, size=steps))
    returns = torch.from_numpy(rng.standard_normal(steps).astype(np.float32))
    variants = [("", False, False), ("-bf16", True, False)]
    if cfg.env.network == "cnn":
        variants.append(("-bf16-cl", True, True))
    for suffix, bf16, channels_last in variants:
        rows.append(Row(f"floor/update{suffix}", update_floor(cfg, policy, batch, last, actions,
                                                              returns, bf16, channels_last),
                        steps))  # fmt: skip
    return rows


def update_floor(cfg, policy: ActorCritic, batch: torch.Tensor, last: torch.Tensor,
                 actions: torch.Tensor, returns: torch.Tensor, bf16: bool,
                 channels_last: bool) -> Callable[[int], None]:  # fmt: skip
    """The A2C update alone on one fixed batch, optionally in bf16 autocast / channels-last."""
    net = copy.deepcopy(policy)
    if channels_last:
        net = net.to(memory_format=torch.channels_last)
        batch = batch.contiguous(memory_format=torch.channels_last)
        last = last.contiguous(memory_format=torch.channels_last)
    algo = cfg.algo
    params = list(net.parameters())
    optimizer = torch.optim.Adam(params, lr=algo.lr, eps=algo.adam_eps, fused=True)  # the trainer's
    autocast = torch.autocast("cpu", dtype=torch.bfloat16) if bf16 else contextlib.nullcontext()

    def run(k: int) -> None:
        for _ in range(k):
            with torch.no_grad(), autocast:
                net(last).value.float()
            with autocast:
                out = net(batch)
                out.logits, out.value = out.logits.float(), out.value.float()
                loss = a2c_loss(out, actions, returns, algo.entropy_coef, algo.value_coef).total
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(params, algo.max_grad_norm)
            optimizer.step()

    return run


def raw_env_row(cfg, threads: int) -> Row:
    """The env without our adapter: ale-py's vector env, or the gymnasium envs in a loop."""
    T, N = cfg.algo.n_steps, cfg.env.num_envs
    rng = np.random.default_rng(1)
    if cfg.env.kind == "atari":
        from mpac.envs.atari import AtariVectorEnv

        (raw,) = AtariVectorEnv(cfg.env.id, N, training=True, num_threads=threads).envs
        raw.reset(seed=np.arange(N, dtype=np.int64))
        n = raw.single_action_space.n

        def run(k: int) -> None:
            for _ in range(k * T):
                raw.step(rng.integers(n, size=N).astype(np.int32))

    else:
        from mpac.envs.classic import ClassicVectorEnv

        envs = ClassicVectorEnv(cfg.env.id, N, cfg.env.get("torque_bins")).envs
        for i, e in enumerate(envs):
            e.reset(seed=i)
        n = envs[0].action_space.n

        def run(k: int) -> None:
            for _ in range(k * T):
                for e, a in zip(envs, rng.integers(n, size=N), strict=True):
                    _, _, term, trunc, _ = e.step(a)
                    if term or trunc:
                        e.reset()

    return Row("raw/env", run, T * N)


# -- measuring --------------------------------------------------------------------------------


def build_rows(
    env: str,
    threads: int,
    demos: Path | None,
    baseline: tuple[str, ModuleType] | None,
    num_envs: int | None = None,
    isa_case: bool = False,
) -> list[Row]:
    """Every row of one env; ``isa_case``: the few that :func:`isa_case` compares, where oneDNN
    is held to a smaller instruction set."""
    import mpac.trainer

    base = base_overrides(env, threads, num_envs)
    a2c = [*base, "algo=a2c"]
    ec = [*base, "algo=mpac", "preferences=[entropy,conserve]"]
    every = [*base, "algo=mpac", "preferences=[entropy,conserve,reference,gail]", f"demos={demos}"]
    ours = "ours/a2c"
    rows = [
        trainer_row(ours, mpac.trainer, a2c, floor="floor/sum", sb3=True, baseline=ours),
        trainer_row("ours/mpac-ec", mpac.trainer, ec, floor="floor/sum-mpac-ec", baseline=ours),
    ]
    if demos is not None and not isa_case:
        rows.append(trainer_row("ours/mpac-all", mpac.trainer, every, floor="floor/sum-mpac-all",
                                baseline=ours))  # fmt: skip
    # the default (precision=auto) against each precision forced
    rows.append(trainer_row("ours/a2c-fp32", mpac.trainer, [*a2c, "precision=fp32"], sb3=True,
                            baseline=ours))  # fmt: skip
    rows.append(trainer_row("ours/a2c-bf16", mpac.trainer, [*a2c, "precision=bf16"],
                            floor="floor/sum-bf16", sb3=True, baseline=ours))  # fmt: skip
    if env == "pong":
        rows.append(trainer_row("ours/a2c-fp32-nchw", mpac.trainer, [*a2c, "precision=fp32"],
                                tweak=contiguous_cnn, sb3=True, baseline=ours))  # fmt: skip
        rows.append(trainer_row("ours/a2c-bf16-fp32-acting", mpac.trainer,
                                [*a2c, "precision=bf16"], tweak=fp32_acting, sb3=True,
                                baseline=ours))  # fmt: skip
    if isa_case:  # the switches below are measured where the CPU is the machine's own
        rows.append(sb3_user_row(env, threads, num_envs))
        return rows
    if env == "pong":
        rows.append(trainer_row("ours/a2c-overlap", mpac.trainer, [*a2c, "env.env_groups=2"],
                                sb3=True, baseline=ours))  # fmt: skip
    rows.append(trainer_row("ours/a2c-foreach-adam", mpac.trainer, a2c, tweak=foreach_adam,
                            sb3=True, baseline=ours))  # fmt: skip
    if baseline is not None:
        tag, module = baseline
        old = [*a2c, "env.env_groups=1"] if env == "pong" else a2c
        rows.append(trainer_row(f"ours/a2c@{tag}", module, old, sb3=True, baseline=ours))
    rows.append(update_row("floor/update-mpac-ec", ec))
    if demos is not None:
        rows.append(update_row("floor/update-mpac-all", every))
    rows.append(sb3_row(env, threads, num_envs))
    rows.append(sb3_user_row(env, threads, num_envs))
    rows += floor_rows(env, threads, num_envs)
    return rows


def timed(row: Row, k: int, threads: int) -> tuple[float, float]:
    """Wall-clock and CPU (this process, all threads) seconds per update over k updates."""
    torch.set_num_threads(threads)
    start, start_cpu = time.perf_counter(), time.process_time()
    row.run(k)
    return (time.perf_counter() - start) / k, (time.process_time() - start_cpu) / k


def measure(rows: list[Row], repeats: int, seconds: float, threads: int, fixed: int | None) -> None:
    """Warm each row up, size its measurement to ``seconds``, then time them round-robin."""
    for row in rows:
        per_update = timed(row, 2, threads)[0]
        if fixed:
            row.updates = fixed
        else:
            per_update = min(per_update, timed(row, 3, threads)[0])
            row.updates = max(3, round(seconds / per_update))
    for r in range(repeats):
        order = rows[r % len(rows) :] + rows[: r % len(rows)]
        for row in order:
            wall, cpu = timed(row, row.updates, threads)
            row.times.append(wall)
            row.cpu.append(cpu)
        print(f"bench: round {r + 1}/{repeats} done", file=sys.stderr, flush=True)


def add_floor_sums(rows: list[Row]) -> list[Row]:
    """``floor/sum``: env + act + update per update, per round (and the bf16 and M-PAC ones)."""
    by = {r.name: r for r in rows}
    out = list(rows)
    for suffix in ("", "-bf16", "-mpac-ec", "-mpac-all"):
        if f"floor/update{suffix}" not in by:
            continue
        parts = [by["floor/env"], by["floor/act"], by[f"floor/update{suffix}"]]
        if suffix == "-bf16" and "floor/update-bf16-cl" in by:  # the faster CNN layout, if any
            cl = by["floor/update-bf16-cl"]
            if np.median(cl.times) < np.median(parts[2].times):
                parts[2] = cl
        rounds = range(len(parts[0].times))
        times = [sum(p.times[i] for p in parts) for i in rounds]
        cpu = [sum(p.cpu[i] for p in parts) for i in rounds]
        out.append(Row(f"floor/sum{suffix}", lambda k: None, parts[0].steps, times=times,
                       cpu=cpu, updates=parts[0].updates))  # fmt: skip
    return out


def table(env: str, rows: list[Row]) -> list[dict]:
    by = {r.name: r for r in rows}
    sb3, sb3_user = by.get("sb3/a2c"), by.get("sb3/a2c-user")

    def paired(num: Row, den: Row, cpu: bool) -> float:
        """Median over rounds of den's time / num's time (= num's steps/s over den's)."""
        a, b = (num.cpu, den.cpu) if cpu else (num.times, den.times)
        return float(np.median([d / n for n, d in zip(a, b, strict=True)]))

    out = []
    for row in rows:
        sps = [row.steps / t for t in row.times]
        entry = {
            "env": env, "row": row.name, "sps": float(np.median(sps)),
            "sps_min": float(min(sps)), "sps_max": float(max(sps)),
            "ms_per_update": 1e3 * float(np.median(row.times)),
            "cpu_sps": row.steps / float(np.median(row.cpu)), "updates": row.updates,
            "repeats": len(row.times),
        }  # fmt: skip
        entry.update({r: float("nan") for r in COLUMNS if r.startswith(RATIOS)})
        for suffix, cpu in (("", False), ("_cpu", True)):
            if row.name.startswith("ours/") and sb3 is not None:
                entry[f"vs_sb3{suffix}"] = paired(row, sb3, cpu)
            if row.name.startswith("ours/") and sb3_user is not None:
                entry[f"vs_sb3_user{suffix}"] = paired(row, sb3_user, cpu)
            if row.baseline and row.baseline in by:
                entry[f"cost_vs_a2c{suffix}"] = 1.0 / paired(row, by[row.baseline], cpu)
            if row.floor and row.floor in by:
                entry[f"vs_floor{suffix}"] = paired(row, by[row.floor], cpu)
        out.append(entry)
    return out


# -- reporting --------------------------------------------------------------------------------


def machine_info(threads: int, argv: list[str]) -> dict:
    import ale_py
    import gymnasium

    try:
        import stable_baselines3

        sb3_version = stable_baselines3.__version__
    except ImportError:
        sb3_version = None
    cpu = platform.processor()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()  # fmt: skip
    return {
        "command": " ".join(["python -m bench.throughput", *argv]),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": commit, "cpu": cpu, "cpu_count": os.cpu_count(),
        "load_average_start": list(os.getloadavg()), "threads": threads,
        "python": platform.python_version(), "torch": torch.__version__,
        "ale_py": ale_py.__version__, "gymnasium": gymnasium.__version__,
        "stable_baselines3": sb3_version, "numpy": np.__version__,
        "mkldnn_bf16": bool(torch.backends.mkldnn.is_available()),
        "native_bf16": native_bf16(), "simd": torch.backends.cpu.get_cpu_capability(),
        "onednn_max_cpu_isa": os.environ.get("ONEDNN_MAX_CPU_ISA", "all"),
    }  # fmt: skip


def fmt(value: float, digits: int = 2) -> str:
    return "" if value != value else f"{value:.{digits}f}"


def pair(entry: dict, ratio: str) -> str:
    wall, cpu = entry[ratio], entry[f"{ratio}_cpu"]
    return "" if wall != wall else f"{fmt(wall)} [{fmt(cpu)}]"


def markdown(entries: list[dict], info: dict) -> str:
    lines = [
        "# Training throughput (env steps/s; medians over rounds; ratios paired within rounds)",
        "",
        f"Command: `{info['command']}`",
        "",
        "Machine: " + ", ".join(f"{k}={info[k]}" for k in info if k != "command"),
        "",
        "Ratios from wall-clock time, and [in brackets] from the CPU time this process used (all",
        "its threads): the second is what the code costs, less the other load on the machine.",
        "",
        "| env | row | steps/s | (min-max) | CPU steps/s | ms/update | vs SB3 | vs SB3 as a user "
        "| cost vs a2c | vs floor |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e in entries:
        lines.append(
            f"| {e['env']} | {e['row']} | {e['sps']:.0f} | {e['sps_min']:.0f}-{e['sps_max']:.0f} "
            f"| {e['cpu_sps']:.0f} | {e['ms_per_update']:.2f} | {pair(e, 'vs_sb3')} "
            f"| {pair(e, 'vs_sb3_user')} "
            f"| {pair(e, 'cost_vs_a2c')} | {pair(e, 'vs_floor')} |"
        )
    return "\n".join(lines) + "\n"


def write(entries: list[dict], info: dict, out: Path) -> None:
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    groups = {"": entries} | {f"_{e['env']}": [x for x in entries if x["env"] == e["env"]]
                              for e in entries}  # fmt: skip
    for suffix, rows in groups.items():  # all envs of this run, and each env on its own
        pd.DataFrame(rows, columns=list(COLUMNS)).to_csv(out / f"throughput{suffix}.csv",
                                                         index=False)  # fmt: skip
        (out / f"throughput{suffix}.md").write_text(markdown(rows, info))
        payload = json.dumps({"machine": info, "rows": rows}, indent=1)
        (out / f"throughput{suffix}.json").write_text(payload)


ISA_CASES = ("AVX2",)  # oneDNN without bf16 arithmetic (AVX2: most laptops, many servers)


def isa_case(isa: str, args: argparse.Namespace, out: Path) -> list[dict]:
    """Pong's main rows (``build_rows(isa_case=True)``) again in a process whose oneDNN is held to
    ``isa`` (``ONEDNN_MAX_CPU_ISA``, read when oneDNN loads), so that the fp32 path of a CPU
    without native bf16 is measured on any machine; its rows' env is ``pong@<isa>``."""
    keep = [f"--repeats={args.repeats}", f"--seconds={args.seconds}", f"--threads={args.threads}"]
    keep += [f"--updates={args.updates}"] if args.updates else []
    keep += [f"--num-envs={args.num_envs}"] if args.num_envs else []
    command = [sys.executable, "-m", "bench.throughput", *keep, "--envs", "pong", "--isa-case",
               "--isa", "", "--no-demos", "--baseline", "", "--out", str(out)]  # fmt: skip
    print(f"bench: pong with ONEDNN_MAX_CPU_ISA={isa}", file=sys.stderr, flush=True)
    subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                   env={**os.environ, "ONEDNN_MAX_CPU_ISA": isa})  # fmt: skip
    rows = json.loads((out / "throughput.json").read_text())["rows"]
    return [{**row, "env": f"pong@{isa}"} for row in rows]


class OneLineParser(argparse.ArgumentParser):
    """A mistake is one line and exit status 2, as every command line of the project's."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"bench.throughput: error: {message}\n")


def check_args(args: argparse.Namespace, parser: OneLineParser) -> None:
    """Refuse, before anything is built or timed, what would fail later."""
    at_least = {"--repeats": (args.repeats, 1), "--updates": (args.updates, 1),
                "--threads": (args.threads, 1), "--num-envs": (args.num_envs, 1)}  # fmt: skip
    for flag, (value, least) in at_least.items():
        if value is not None and value < least:
            parser.error(f"{flag} must be at least {least}, not {value}")
    if not args.seconds > 0:
        parser.error(f"--seconds must be > 0, not {args.seconds}")
    for env in args.envs.split(","):
        try:  # the env's config as every row composes it
            compose_config([*base_overrides(env, args.threads, args.num_envs), "algo=a2c"])
        except ConfigError as exc:
            parser.error(f"--envs {env}: {exc}")
    if problem := folder_problem(args.out):
        parser.error(f"--out {args.out} {problem}")


def main(argv: list[str] | None = None) -> list[dict]:
    argv = sys.argv[1:] if argv is None else argv
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=6.0, help="per measurement")
    parser.add_argument("--updates", type=int, default=None, help="fixed updates per measurement")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--envs", default=",".join(ENVS))
    parser.add_argument("--num-envs", type=int, default=None,
                        help="parallel envs of every row (default: each env's own)")  # fmt: skip
    parser.add_argument("--baseline", default=BASELINE_TAG,
                        help="git tag of the trainer to compare with ('' for none)")  # fmt: skip
    parser.add_argument("--no-demos", action="store_true", help="skip the mpac-all rows")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    parser.add_argument("--isa", default=",".join(ISA_CASES),
                        help="oneDNN instruction sets to hold the CNN env to, each in a process "
                        "of its own, beside the machine's own ('' for none)")  # fmt: skip
    parser.add_argument("--isa-case", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    check_args(args, parser)
    torch.set_num_threads(args.threads)
    info = machine_info(args.threads, argv)
    entries: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="mpac-bench-") as tmp:
        checkout = Path(tmp) / "baseline"
        baseline = None
        if args.baseline:
            try:
                baseline = (args.baseline, baseline_trainer(args.baseline, checkout))
            except BaselineError as exc:
                parser.error(str(exc))
            remove_worktree(checkout)  # the module is loaded; the checkout is no longer needed
        for env in args.envs.split(","):
            demos = None if args.no_demos else make_demo_file(env, Path(tmp) / f"{env}.npz")
            rows = build_rows(env, args.threads, demos, baseline, args.num_envs, args.isa_case)
            measure(rows, args.repeats, args.seconds, args.threads, args.updates)
            entries += table(env, add_floor_sums(rows))
            del rows
            if env == "pong" and not args.isa_case:  # the CNN: what oneDNN's ISA decides
                for isa in filter(None, args.isa.split(",")):
                    entries += isa_case(isa, args, Path(tmp) / f"isa-{isa}")
            info["load_average_end"] = list(os.getloadavg())
            write(entries, info, args.out)  # after each env, so a late failure loses nothing
    print(markdown(entries, info))
    return entries


if __name__ == "__main__":
    main()
