"""algo=sb3_ppo: Stable-Baselines3's PPO with rl-baselines3-zoo's Atari settings, run and
evaluated as ours."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
import torch
import yaml

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from mpac.config import compose_config, config_hash  # noqa: E402
from mpac.demos import load_policy  # noqa: E402
from mpac.envs import make_train_env  # noqa: E402
from mpac.learner import EpochStats  # noqa: E402
from mpac.networks import ActorCritic  # noqa: E402
from mpac.peers import sb3, sb3_ppo  # noqa: E402
from mpac.run import run  # noqa: E402
from mpac.train import main  # noqa: E402
from tests.conftest import TIMING_COLUMNS, run_training  # noqa: E402
from tests.test_resume import checkpoint_epoch, kill_mid_epoch, start  # noqa: E402

# rl-baselines3-zoo, hyperparams/ppo.yml, key atari (and SB3's defaults where it sets none)
ZOO_ATARI = {"n_steps": 128, "n_epochs": 4, "batch_size": 256, "lr": 2.5e-4,
             "lr_schedule": "linear", "clip_range": 0.1, "clip_range_schedule": "linear",
             "value_coef": 0.5, "entropy_coef": 0.01, "gamma": 0.99, "gae_lambda": 0.95,
             "max_grad_norm": 0.5, "normalize_advantage": True, "adam_eps": 1e-5}  # fmt: skip


def config(tmp_path, *overrides: str):
    return compose_config(["algo=sb3_ppo", *overrides, f"run_dir={tmp_path / 'run'}"])


def model_for(cfg, cls=sb3_ppo.TrackedPPO):
    model = sb3_ppo.make_sb3_ppo(cfg, make_train_env(cfg.env, num_threads=1), cls=cls)
    model.budget_steps = sb3_ppo.budget_env_steps(cfg)
    return model


def test_the_config_composes_with_the_zoos_atari_values(tmp_path):
    cfg = config(tmp_path, "env=pong")
    assert {k: cfg.algo[k] for k in ZOO_ATARI} == ZOO_ATARI
    assert cfg.precision == "fp32" and not cfg.preferences
    assert cfg.env.num_envs == 16  # ours, not the zoo's 8: every ALE run's budget (the docstring)
    model = model_for(cfg)
    assert (model.n_steps, model.n_epochs, model.batch_size) == (128, 4, 256)
    assert (model.gamma, model.gae_lambda, model.ent_coef, model.vf_coef) == (0.99, 0.95, 0.01, 0.5)
    assert model.max_grad_norm == 0.5 and model.normalize_advantage is True
    assert model.clip_range_vf is None and model.target_kl is None
    assert model.n_envs == model.get_env().num_envs == 16
    assert type(model.rollout_buffer) is sb3_ppo.CarriedRolloutBuffer
    assert model.policy.features_extractor.__class__.__name__ == "NatureCNN"
    assert not list(model.policy.mlp_extractor.parameters())  # heads straight on the trunk
    group = model.policy.optimizer.param_groups[0]
    assert type(model.policy.optimizer) is torch.optim.Adam
    assert (group["lr"], group["eps"], group["betas"]) == (2.5e-4, 1e-5, (0.9, 0.999))


def test_constant_schedules_when_asked(tmp_path):
    cfg = config(tmp_path, "env=cartpole", "algo.lr_schedule=constant",
                 "algo.clip_range_schedule=constant")  # fmt: skip
    model = model_for(cfg)
    assert model.lr_schedule(1.0) == model.lr_schedule(0.0) == 2.5e-4
    assert model.clip_range(1.0) == model.clip_range(0.0) == 0.1


@pytest.mark.parametrize(("scale", "budget"), [("small", 6 * 400 * 16), ("paper", 100 * 6250 * 16)])
def test_the_linear_schedules_span_the_whole_budget(scale, budget, tmp_path):
    """From the zoo's value at env step 0 to 0 at the budget's end (paper: 10M, the zoo's
    n_timesteps), linearly in env steps: what each update after a resume reads too."""
    cfg = config(tmp_path, "env=pong", f"scale={scale}")
    model = model_for(cfg)
    assert model.budget_steps == budget
    for steps, fraction in ((0, 1.0), (budget // 4, 0.75), (budget // 2, 0.5), (budget, 0.0)):
        model._update_current_progress_remaining(steps, 2048)  # an epoch's learn() total: unused
        assert model._current_progress_remaining == fraction
        assert model.lr_schedule(model._current_progress_remaining) == 2.5e-4 * fraction
        assert model.clip_range(model._current_progress_remaining) == 0.1 * fraction


def test_a_run_reaches_the_schedules_end_at_its_last_update(tmp_path):
    """2 epochs x 64 steps x 8 envs, rollouts of 32 x 8: the last update comes at the budget's
    end, where the learning rate and the clip range reach 0; half-way, half their values."""
    cfg = config(tmp_path, "env=cartpole", "seed=1", "budget.epochs=2", "algo.n_steps=32",
                 "budget.steps_per_epoch=64", "budget.eval_episodes=1")  # fmt: skip
    learner = sb3_ppo.SB3PPO(cfg)
    optimizer, logged = learner.model.policy.optimizer, learner.model.logger.name_to_value
    for epoch, fraction in ((1, 0.5), (2, 0.0)):
        learner.train_epoch(EpochStats(), lambda n: None)
        assert learner.env_steps == epoch * 64 * 8
        assert optimizer.param_groups[0]["lr"] == 2.5e-4 * fraction
        assert logged["train/clip_range"] == 0.1 * fraction
    # 4 rollouts of 256, each 4 passes of one minibatch of 256
    assert learner.updates == 4 * 4


def test_epochs_that_end_inside_rollouts_train_as_sb3s_own_learn(tmp_path):
    """3 epochs of 64 steps, rollouts of 48: two epochs end inside a rollout, which the next one
    finishes. The policy is SB3's PPO ``learn`` over the whole budget at once, to the bit."""
    overrides = ["env=cartpole", "seed=4", "budget.epochs=3", "budget.steps_per_epoch=64",
                 "budget.eval_episodes=2", "algo.n_steps=48", "algo.batch_size=96"]  # fmt: skip
    cfg = config(tmp_path, *overrides)
    summary = run(sb3_ppo.SB3PPO(cfg), cfg)
    assert summary["env_steps"] == 3 * 64 * 8 and summary["updates"] == 4 * 4 * 4
    ours, _ = load_policy(tmp_path / "run" / "policy.pt")
    whole = model_for(cfg, cls=PPO)
    whole.learn(3 * 64 * 8)
    assert whole.num_timesteps == 3 * 64 * 8
    spec = make_train_env(cfg.env).spec
    theirs = sb3.to_actor_critic(whole.policy, "mlp", spec.obs_shape, spec.n_actions)
    for key, value in theirs.state_dict().items():
        torch.testing.assert_close(ours.state_dict()[key], value, rtol=0, atol=0)


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory):
    """``env=pong scale=smoke``, our A2C and the PPO peer."""
    base = tmp_path_factory.mktemp("smoke")
    args = ("env=pong", "scale=smoke", "seed=1")
    return base, {a: run_training(base / a, *args, f"algo={a}") for a in ("a2c", "sb3_ppo")}


def test_an_ale_smoke_run_writes_our_run_files(smoke_runs):
    base, metrics = smoke_runs
    ours, peer = metrics["a2c"], metrics["sb3_ppo"]
    files = {a: sorted(p.name for p in (base / a).iterdir()) for a in metrics}
    assert files["sb3_ppo"] == files["a2c"] == ["config.yaml", "metrics.csv", "policy.pt",
                                                "summary.json"]  # fmt: skip
    assert list(peer.columns) == list(ours.columns)
    for column in ("env_steps", "epoch", "eval_episodes"):
        assert list(peer[column]) == list(ours[column])
    assert list(peer.env_steps) == [0, 160, 320]
    # 20 steps of 16 envs, short of a first rollout of 128: nothing trained yet, as SB3's learn
    assert (peer.updates == 0).all() and peer["loss/policy"].isna().all()
    assert peer.eval_return_mean.notna().all()
    summaries = {a: json.loads((base / a / "summary.json").read_text()) for a in metrics}
    assert summaries["sb3_ppo"].keys() == summaries["a2c"].keys()
    summary = summaries["sb3_ppo"]
    assert summary["algo"] == "sb3_ppo" and summary["precision"] == "fp32"
    assert summary["final_score"] == peer.eval_return_mean.iloc[-1]
    assert summary["versions"]["stable-baselines3"] not in ("", "absent")
    config_file = yaml.safe_load((base / "sb3_ppo" / "config.yaml").read_text())
    assert config_file["algo"]["clip_range"] == 0.1 and config_file["algo"]["n_epochs"] == 4
    assert summary["config_hash"] == config_hash(compose_config(
        ["env=pong", "scale=smoke", "seed=1", "algo=sb3_ppo", "run_dir=elsewhere"]))  # fmt: skip
    policy, meta = load_policy(base / "sb3_ppo" / "policy.pt")  # our format, our loader
    assert isinstance(policy, ActorCritic) and meta["n_actions"] == 6
    assert not list(base.glob("*/checkpoint.pt"))


def test_a_killed_peer_run_resumes_exactly(tmp_path):
    """Pendulum's envs are snapshotted: the resumed curve is the uninterrupted one, though the
    checkpoint falls inside a rollout (1000 steps an epoch, rollouts of 128)."""
    args = ["env=pendulum", "algo=sb3_ppo", "seed=5", "budget.epochs=4",
            "budget.steps_per_epoch=1000", "budget.eval_episodes=2"]  # fmt: skip
    reference = run_training(tmp_path / "whole", *args).drop(columns=TIMING_COLUMNS)
    run_dir = tmp_path / "killed"
    seen = kill_mid_epoch(start(run_dir, *args), run_dir, after_epoch=2)
    epoch = checkpoint_epoch(run_dir)
    assert 2 <= epoch < 4
    rollout = torch.load(run_dir / "checkpoint.pt", weights_only=True)["trainer"]["rollout"]
    assert rollout["pos"] == epoch * 1000 % 128 > 0
    resumed = run_training(run_dir, *args).drop(columns=TIMING_COLUMNS)
    before = seen.drop(columns=TIMING_COLUMNS).iloc[: epoch + 1]
    pd.testing.assert_frame_equal(resumed.iloc[: len(before)], before)
    pd.testing.assert_frame_equal(resumed, reference)
    assert reference.updates.iloc[-1] == 4 * 1000 // 128 * 4 * math.ceil(128 * 8 / 256)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["resumed"] and not (run_dir / "checkpoint.pt").exists()


def test_a_killed_ale_run_continues_with_every_row(tmp_path):
    """ALE emulators cannot be snapshotted: the resumed run re-seeds its envs, ends the carried
    rollout's episodes at the checkpoint, and keeps every row and every update."""
    args = ["env=pong", "algo=sb3_ppo", "budget.epochs=3", "budget.steps_per_epoch=50",
            "budget.eval_episodes=2", "budget.eval_max_steps=30", "algo.n_steps=32",
            "algo.batch_size=128"]  # fmt: skip
    run_dir = tmp_path / "run"
    seen = kill_mid_epoch(start(run_dir, *args), run_dir, after_epoch=1)
    checkpoint = torch.load(run_dir / "checkpoint.pt", weights_only=True)
    assert checkpoint["trainer"]["rollout"]["pos"] == checkpoint["epoch"] * 50 % 32
    resumed = run_training(run_dir, *args)
    assert list(resumed.epoch) == [0, 1, 2, 3]
    assert list(resumed.env_steps) == [0, 800, 1600, 2400]
    assert list(resumed.updates) == [0, 16, 48, 64]  # rollouts end at steps 32, 64, 96, 128
    n = checkpoint["epoch"] + 1
    pd.testing.assert_frame_equal(resumed.iloc[:n], seen.iloc[:n])
    assert json.loads((run_dir / "summary.json").read_text())["resumed"]


def test_a_re_seeded_resume_ends_the_carried_rollouts_episodes_as_a_time_limit(tmp_path):
    """Where the envs cannot be restored, each episode still running at the checkpoint ends
    there: its last reward gains gamma V(s') (SB3's truncation bootstrap), the others keep
    theirs, and the next epoch finishes the rollout from re-seeded envs."""
    cfg = config(tmp_path, "env=cartpole", "seed=3", "algo.n_steps=32",
                 "budget.steps_per_epoch=20", "budget.eval_episodes=1")  # fmt: skip
    learner = sb3_ppo.SB3PPO(cfg)
    learner.train_epoch(EpochStats(), lambda n: None)
    state = {**learner.state_dict(), "env_state": None}  # as an ALE checkpoint holds
    assert state["rollout"]["pos"] == 20 and learner.updates == 0
    resumed = sb3_ppo.SB3PPO(cfg)
    assert resumed.load_state_dict(state, epoch=1) is False
    running = ~state["last_episode_starts"].astype(bool)
    assert running.any()
    with torch.no_grad():
        obs = torch.as_tensor(state["last_obs"])
        values = resumed.model.policy.predict_values(obs).flatten().numpy()
    rewards = resumed.model.rollout_buffer.rewards
    expected = state["rollout"]["rewards"][19] + 0.99 * values * running
    np.testing.assert_allclose(rewards[19], expected, rtol=1e-6)
    np.testing.assert_array_equal(rewards[:19], state["rollout"]["rewards"][:19])
    assert resumed.model._last_obs is None  # the next learn() resets the re-seeded envs
    resumed.train_epoch(EpochStats(), lambda n: None)  # steps 20..40: the rollout ends at 32
    assert resumed.updates == 4 * 1 and resumed.model.rollout_buffer.pos == 8


@pytest.mark.parametrize(
    ("override", "named"),
    [("precision=bf16", "algo=sb3_ppo trains in fp32 only"),
     ("preferences=[entropy]", "algo=sb3_ppo takes no preferences"),
     ("algo.lr_schedule=cosine", "algo.lr_schedule must be one of constant, linear")],
)  # fmt: skip
def test_what_the_peer_cannot_honour_is_one_line_exit_2(override, named, tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert main(["env=pong", "scale=smoke", "algo=sb3_ppo", f"run_dir={run_dir}", override]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], lines
    assert not run_dir.exists()
