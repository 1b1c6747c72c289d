"""algo=sb3_a2c: Stable-Baselines3's A2C with our a2c's settings, run and evaluated as ours."""

from __future__ import annotations

import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

pytest.importorskip("stable_baselines3")

from mpac.config import compose_config, config_hash  # noqa: E402
from mpac.demos import load_policy  # noqa: E402
from mpac.envs import make_train_env  # noqa: E402
from mpac.networks import ActorCritic  # noqa: E402
from mpac.peers import sb3  # noqa: E402
from mpac.plan.sweeps import Cell, SweepError, Variant, load_sweeps, train_overrides  # noqa: E402
from mpac.train import main  # noqa: E402
from tests.conftest import TIMING_COLUMNS, run_training  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TINY = ("env=cartpole", "seed=2", "budget.epochs=2", "budget.steps_per_epoch=100",
        "budget.eval_episodes=3")  # fmt: skip


def config(tmp_path: Path, env: str, algo: str = "sb3_a2c"):
    return compose_config([f"env={env}", f"algo={algo}", f"run_dir={tmp_path / 'run'}"])


def model_for(cfg):
    return sb3.make_sb3_a2c(cfg, make_train_env(cfg.env, num_threads=1))


@pytest.mark.parametrize("env", ["pendulum", "pong"])
def test_sb3_hyperparameters_are_our_a2cs(env, tmp_path):
    ours, cfg = config(tmp_path, env, "a2c"), config(tmp_path, env)
    # sb3_a2c.yaml is a2c.yaml renamed, and it fixes fp32 (SB3 has no autocast)
    assert {**cfg.algo, "name": "a2c", "precision": None} == dict(ours.algo)
    assert cfg.precision == "fp32"
    algo = ours.algo
    model = model_for(cfg)
    assert model.lr_schedule(1.0) == model.lr_schedule(0.0) == algo.lr  # constant
    assert (model.n_steps, model.gamma, model.gae_lambda) == (algo.n_steps, algo.gamma, 1.0)
    assert (model.ent_coef, model.vf_coef) == (algo.entropy_coef, algo.value_coef)
    assert model.max_grad_norm == algo.max_grad_norm
    assert model.normalize_advantage is False
    assert model.n_envs == ours.env.num_envs == model.get_env().num_envs
    assert model.get_env().reward_scale == algo.reward_scale
    optimizer = model.policy.optimizer
    assert type(optimizer) is torch.optim.Adam
    group = optimizer.param_groups[0]
    assert (group["lr"], group["eps"], group["betas"]) == (algo.lr, algo.adam_eps, (0.9, 0.999))
    assert group["weight_decay"] == 0 and not group["amsgrad"]


def assert_orthogonal(weight: torch.Tensor, gain: float) -> None:
    w = weight.detach().reshape(weight.shape[0], -1).double() / gain
    gram = w @ w.T if w.shape[0] <= w.shape[1] else w.T @ w
    torch.testing.assert_close(gram, torch.eye(len(gram), dtype=gram.dtype), atol=1e-4, rtol=0)


@pytest.mark.parametrize("env", ["pendulum", "pong"])
def test_sb3_network_is_ours_with_our_orthogonal_init(env, tmp_path):
    cfg = config(tmp_path, env)
    policy = model_for(cfg).policy
    spec = make_train_env(cfg.env).spec
    ours = ActorCritic(cfg.env.network, spec.obs_shape, spec.n_actions)
    trunk = sb3._layers(policy.features_extractor)
    shapes = [tuple(p.shape) for m in [*trunk, policy.action_net, policy.value_net]
              for p in (m.weight, m.bias)]  # fmt: skip
    assert shapes == [tuple(p.shape) for p in ours.parameters()]
    assert sum(p.numel() for p in policy.parameters()) == sum(p.numel() for p in ours.parameters())
    assert not list(policy.mlp_extractor.parameters())  # heads straight on the shared trunk
    gains = [math.sqrt(2)] * len(trunk) + [0.01, 1.0]
    for layer, gain in zip([*trunk, policy.action_net, policy.value_net], gains, strict=True):
        assert_orthogonal(layer.weight, gain)
        assert not layer.bias.any()
    # with SB3's weights our network computes what SB3's does, preprocessing included
    copy = sb3.to_actor_critic(policy, cfg.env.network, spec.obs_shape, spec.n_actions)
    if spec.obs_dtype == "uint8":
        obs = torch.randint(0, 256, (4, *spec.obs_shape), dtype=torch.uint8)
    else:
        obs = torch.randn(4, *spec.obs_shape)
    with torch.no_grad():
        torch.testing.assert_close(sb3.EvalPolicy(policy).logits(obs), copy.logits(obs))
        torch.testing.assert_close(policy.predict_values(obs).squeeze(-1), copy(obs).value)


def test_the_vec_env_scales_the_reward_and_keeps_unscaled_returns(tmp_path):
    cfg = config(tmp_path, "pendulum")
    plain, scaled = make_train_env(cfg.env), sb3.OurVecEnv(make_train_env(cfg.env), 0, 0.1)
    plain.reset(seeds=scaled.seeds)
    scaled.reset()
    actions = np.arange(cfg.env.num_envs) % 11
    for _ in range(200):  # Pendulum's time limit: every episode ends, truncated
        step = plain.step(actions)
        obs, reward, dones, infos = scaled.step(actions)
        np.testing.assert_array_equal(obs, step.obs)
        np.testing.assert_allclose(reward, 0.1 * step.reward, rtol=1e-6)
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert scaled.episode_returns == step.episode_returns and len(step.episode_returns) == 8


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A tiny a2c run and the same as sb3_a2c."""
    base = tmp_path_factory.mktemp("runs")
    metrics = {a: run_training(base / a, *TINY, f"algo={a}") for a in ("a2c", "sb3_a2c")}
    return base, metrics


def test_a_peer_run_writes_our_run_files(runs):
    base, metrics = runs
    ours, peer = metrics["a2c"], metrics["sb3_a2c"]
    assert list(peer.columns) == list(ours.columns)
    assert len(peer) == len(ours) == 3
    for column in ("env_steps", "epoch", "updates", "eval_episodes"):
        assert list(peer[column]) == list(ours[column])
    assert list(peer.env_steps) == [0, 800, 1600]
    trained = peer.iloc[1:][["loss/policy", "loss/value", "loss/entropy", "wall_s"]]
    assert trained.notna().all(axis=None)
    assert peer["train_episodes"].iloc[1:].gt(0).all()
    summaries = {a: json.loads((base / a / "summary.json").read_text()) for a in metrics}
    assert summaries["sb3_a2c"].keys() == summaries["a2c"].keys()
    summary = summaries["sb3_a2c"]
    assert summary["final_score"] == peer.eval_return_mean.iloc[-1]
    assert summary["algo"] == "sb3_a2c" and summary["updates"] == 40
    assert summary["versions"]["stable-baselines3"] not in ("", "absent")
    assert summary["config_hash"] != summaries["a2c"]["config_hash"]
    config = yaml.safe_load((base / "sb3_a2c" / "config.yaml").read_text())
    assert config["algo"]["name"] == "sb3_a2c"
    assert summary["config_hash"] == config_hash(compose_config([*TINY, "algo=sb3_a2c",
                                                                 "run_dir=elsewhere"]))  # fmt: skip
    policy, meta = load_policy(base / "sb3_a2c" / "policy.pt")  # our format, our loader
    assert meta["n_actions"] == 2 and isinstance(policy, ActorCritic)
    assert not list((base / "sb3_a2c").glob(".*.tmp")) and not list(base.glob("*/checkpoint.pt"))


def test_same_seed_gives_identical_metrics_even_over_a_finished_run(runs, tmp_path):
    """SB3 on CPU is deterministic: seeded Python, NumPy and torch, one thread, our env seeds and
    our evaluation generator. A finished run_dir is trained anew, as mpac.train does."""
    base, metrics = runs
    again = tmp_path / "again"
    shutil.copytree(base / "sb3_a2c", again)
    (again / "metrics.csv").write_text("stale\n")
    rerun = run_training(again, *TINY, "algo=sb3_a2c")
    assert rerun.drop(columns=TIMING_COLUMNS).equals(
        metrics["sb3_a2c"].drop(columns=TIMING_COLUMNS)
    )
    other = run_training(tmp_path / "other", *TINY, "algo=sb3_a2c", "seed=3")
    assert not other.drop(columns=TIMING_COLUMNS).equals(rerun.drop(columns=TIMING_COLUMNS))


def test_without_sb3_it_says_how_to_install_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if absent
    monkeypatch.delitem(sys.modules, "mpac.peers.sb3")
    run_dir = tmp_path / "run"
    assert main([*TINY, "algo=sb3_a2c", f"run_dir={run_dir}", "progress=none"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "pip install -e '.[bench]'" in lines[0], lines
    assert not run_dir.exists()


@pytest.mark.parametrize(
    ("override", "named"),
    [("precision=bf16", "fp32 only"), ("preferences=[entropy]", "takes no preferences")],
)
def test_what_the_peer_cannot_honour_is_refused(override, named, tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert main([*TINY, "algo=sb3_a2c", f"run_dir={run_dir}", override]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], lines
    assert not run_dir.exists()


def test_the_workflow_dispatches_it_from_a_sweep_variant(tmp_path):
    cell = Cell("pendulum", Variant("sb3", "SB3 A2C", "sb3_a2c"), 0)
    budget = {"epochs": 1, "steps_per_epoch": 5, "eval_episodes": 1, "eval_max_steps": 5}
    cfg = compose_config([*train_overrides(cell, "smoke", budget), f"run_dir={tmp_path}"])
    assert cfg.algo.name == "sb3_a2c" and not cfg.preferences
    shutil.copytree(ROOT / "sweeps", tmp_path / "sweeps")
    shutil.copytree(ROOT / "workflow" / "schemas", tmp_path / "workflow" / "schemas")
    path = tmp_path / "sweeps" / "fig1b.yaml"
    data = yaml.safe_load(path.read_text())
    data["variants"].append({"id": "sb3-a2c", "algo": "sb3_a2c"})
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert load_sweeps(tmp_path / "sweeps").variant("sb3-a2c").algo == "sb3_a2c"
    data["variants"][-1]["preferences"] = ["entropy"]
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SweepError, match="algo sb3_a2c takes no preferences"):
        load_sweeps(tmp_path / "sweeps")
