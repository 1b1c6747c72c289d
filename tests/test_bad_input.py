"""Bad input at the command line: one clear line on stderr, exit status 2, nothing written.

Each case runs ``mpac.train.main`` in-process on a tiny Pendulum run; its ``run_dir`` must not
exist afterwards (or, where the case is that ``run_dir`` is a file or holds another run, be as it
was)."""

from pathlib import Path

import pytest
import torch

from mpac.preferences.torque import Torque
from mpac.runfiles import save_checkpoint
from mpac.train import main

BASE = ["env=pendulum", "algo=mpac", "budget.epochs=1", "budget.steps_per_epoch=100",
        "budget.eval_episodes=1", "progress=none"]  # fmt: skip

# (overrides, a piece of the one line expected)
CASES = [
    (["env.torque_bins=1"], "env.torque_bins must be at least 2, got 1"),
    (["env.torque_bins=0"], "env.torque_bins must be at least 2, got 0"),
    (["env.torque_bins=abc"], "could not be converted to Integer"),
    (["env=cartpole", "+env.torque_bins=5"], "env.torque_bins discretises Pendulum's torque"),
    (["preferences=[entropy,entropy]"], "preferences lists entropy twice"),
    (["preferences=[entropy,nope]"], "unknown preference 'nope'"),
    (["algo.lr=-1"], "algo.lr must be > 0"),
    (["algo.lr=inf"], "algo.lr must be finite"),
    (["algo.reward_scale=nan"], "algo.reward_scale must be finite"),
    (["algo.gamma=1.5"], "algo.gamma must be in (0, 1]"),
    (["algo.n_steps=0"], "algo.n_steps must be > 0"),
    (["algo.lambda_lr=0"], "algo.lambda_lr must be > 0"),
    (["algo.entropy_coef=-0.1"], "algo.entropy_coef must be >= 0"),
    (["algo.multiplier=adam"], "algo.multiplier must be one of sgd, pid, got 'adam'"),
    (["+algo.multiplier=pi"], "algo.multiplier must be one of sgd, pid, got 'pi'"),
    (["algo.multiplier=pid", "algo.pid.kp=-1"], "algo.pid.kp must be >= 0, got -1.0"),
    (["algo.multiplier=pid", "algo.pid.kd=-0.5"], "algo.pid.kd must be >= 0, got -0.5"),
    (["algo.multiplier=pid", "algo.pid.kp=inf"], "algo.pid.kp must be finite"),
    (["algo.multiplier=pid", "algo.pid.ema=1"], "algo.pid.ema must be in [0, 1), got 1.0"),
    (["algo.multiplier=pid", "algo.pid.kp=abc"], "could not be converted to Float"),
    (["algo.multiplier=pid", "algo.pid.ki=-0.1"], "algo.pid.ki must be >= 0, got -0.1"),
    (["algo.multiplier=pid", "algo.pid.setpoint=0"], "setpoint must be in (0, 1], got 0.0"),
    (["algo.multiplier=pid", "algo.pid.setpoint=1.5"], "algo.pid.setpoint must be in (0, 1]"),
    (["algo.multiplier=pid", "algo.pid.kq=1"], "Key 'kq' not in 'PIDGains'"),
    (["algo.multiplier=pid", "algo.pid.lambda_max.conserve=0"],
     "algo.pid.lambda_max.conserve must be > 0, got 0.0"),
    (["algo.multiplier=pid", "algo.pid.lambda_max.gail=1"],
     "algo.pid.lambda_max.gail caps a preference this run does not have"),
    (["algo.pid.lambda_max.conserve=10"],
     "algo.multiplier=sgd does not have; add algo.multiplier=pid"),
    (["algo.pid.kp=0.5"], "which algo.multiplier=sgd does not read"),
    (["algo=a2c", "algo.multiplier=pid"], "algo.multiplier=pid updates M-PAC's multipliers"),
    (["env.num_envs=0"], "env.num_envs must be > 0"),
    (["budget.eval_episodes=0"], "budget.eval_episodes must be > 0"),
    (["budget.epochs=0"], "budget.epochs must be > 0"),
    (["budget.steps_per_epoch=3"], "must be a multiple of algo.n_steps (5)"),
    (["budget.steps_per_epoch=12"], "must be a multiple of algo.n_steps (5)"),
    (["env=nope"], "Could not find 'env/nope'"),
    (["algo=nope"], "Could not find 'algo/nope'"),
    (["precision=fp16"], "precision must be one of auto, fp32, bf16"),
    (["threads=0"], "threads must be > 0"),
    (["scale=huge"], "scale 'huge' has no budget"),
    (["preferences.conserve.eta=2"], "eta must be in (0, 1]"),
    (["preferences.entropy.threshold=abc"], "could not be converted to Float"),
    (["preferences=[entropy,reference]"], "no demonstration file given"),
    (["preferences=[entropy,reference]", "demos=/nonexistent/d.npz"], "does not exist"),
    (["seed=-1"], "seed must be in 0.."),
    (["seed=10000000"], "seed must be in 0.."),
    (["device=tpu"], "device must be one of auto, cpu, cuda"),
    (["logger=[foo]"], "unknown logger 'foo'"),
    (["logger=[csv,csv]"], "logger lists csv twice"),
    (["eval.greedy=maybe"], "is not a valid bool"),
    (["progress=loud"], "progress must be one of"),
    (["foo=1"], "Key 'foo' is not in struct"),
    (["algo=a2c", "preferences=[entropy]"], "algo=a2c takes no preferences"),
    (["algo=sb3_a2c", "precision=bf16"], "algo=sb3_a2c trains in fp32 only"),
    (["algo=sb3_ppo", "precision=bf16"], "algo=sb3_ppo trains in fp32 only"),
    (["algo=sb3_ppo", "preferences=[entropy]"], "algo=sb3_ppo takes no preferences"),
    (["algo=sb3_ppo", "algo.n_epochs=0"], "algo.n_epochs must be > 0"),
    (["algo=sb3_ppo", "algo.batch_size=1"], "algo.batch_size must be > 1"),
    (["algo=sb3_ppo", "algo.gae_lambda=1.5"], "algo.gae_lambda must be in [0, 1]"),
    (["algo=sb3_ppo", "algo.clip_range=0"], "algo.clip_range must be > 0"),
    (["algo=sb3_ppo", "algo.clip_range_schedule=exp"], "algo.clip_range_schedule must be one of"),
    (["algo=a2c", "+algo.n_epochs=4"], "Key 'n_epochs' not in 'AlgoConfig'"),
    (["preferences.gail.violation=sometimes"], "preferences.gail"),
    (["env.shared_trunk=maybe"], "is not a valid bool"),
    # more envs or evaluation episodes than their seed streams hold (mpac/seeding.py), and an ALE
    # run longer than the seeds its resume re-seeds from
    (["env.num_envs=129"], "env.num_envs must be at most 128"),
    (["budget.eval_episodes=129"], "budget.eval_episodes must be at most 128"),
    (["env=pong", "budget.epochs=114"], "budget.epochs x env.num_envs must be at most 1811"),
    # refused by what the config builds: a preference (README, "Adding a preference") or an env
    (["env=acrobot", "preferences=[entropy,torque]"],
     "torque needs an env with torque_bins (pendulum), not Acrobot-v1"),
    (["env=pong", "env.env_groups=3"], "16 envs do not split into 3 equal groups"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("overrides", "expected"), [pytest.param(*c, id=" ".join(c[0])) for c in CASES]
)
def test_bad_value_is_one_line_exit_2_nothing_written(overrides, expected, tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert main([*BASE, *overrides, f"run_dir={run_dir}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("mpac.train: error: "), err
    assert expected in err, err
    assert not run_dir.exists()


def test_run_dir_that_is_a_file(tmp_path, capsys):
    path = tmp_path / "a_file"
    path.write_text("mine")
    assert main([*BASE, f"run_dir={path}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "exists and is not a directory" in err, err
    assert path.read_text() == "mine"


def test_device_cuda_without_a_gpu(tmp_path, capsys, monkeypatch):
    """One line, not a traceback, wherever torch sees no CUDA device."""
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    run_dir = tmp_path / "run"
    assert main([*BASE, "device=cuda", f"run_dir={run_dir}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "device=cuda but torch sees no CUDA device" in err, err
    assert not run_dir.exists()


def test_the_command_line_itself(tmp_path):
    """The same through ``python -m mpac.train``: the exit status and one line on stderr."""
    import subprocess
    import sys

    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "mpac.train", *BASE, "env.torque_bins=1", f"run_dir={run_dir}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=Path(__file__).parents[1])
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert not run_dir.exists()


def test_a_users_preference_refuses_a_config_in_one_line(tmp_path, capsys, monkeypatch):
    """A preference's ``__init__`` may refuse the env it is given with a ValueError (README,
    "Adding a preference"): one line naming it, exit 2, nothing written."""

    def refuse(self, cfg, ctx):
        raise ValueError(f"torque wants at least 21 bins, not {ctx.env_cfg.torque_bins}\nmore")

    monkeypatch.setattr(Torque, "__init__", refuse)
    run_dir = tmp_path / "run"
    assert main([*BASE, "preferences=[entropy,torque]", f"run_dir={run_dir}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "mpac.train: error: torque wants at least 21 bins, not 11", err
    assert not run_dir.exists()


def finished(run_dir: Path, *overrides: str) -> dict[Path, bytes]:
    """A finished run in ``run_dir``; its files' bytes."""
    assert main([*BASE, *overrides, f"run_dir={run_dir}"]) == 0
    return {f: f.read_bytes() for f in run_dir.iterdir()}


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def test_a_finished_run_is_neither_overwritten_nor_trained_again(tmp_path, capsys):
    run_dir = tmp_path / "run"
    before = finished(run_dir, "seed=0")
    capsys.readouterr()
    assert main([*BASE, "seed=1", f"run_dir={run_dir}"]) == 2
    line = one_line(capsys)
    assert line == (
        f"mpac.train: error: run_dir {run_dir} holds a finished run of another config (pendulum, "
        f"mpac, seed 0); choose another run_dir, or add --overwrite to replace it"
    )
    assert {f: f.read_bytes() for f in run_dir.iterdir()} == before
    assert main([*BASE, "seed=0", "progress=log", f"run_dir={run_dir}"]) == 0  # not identity
    assert "holds this run, finished (final score " in one_line(capsys)
    assert {f: f.read_bytes() for f in run_dir.iterdir()} == before
    assert main([*BASE, "seed=1", f"run_dir={run_dir}", "--overwrite"]) == 0
    assert '"seed": 1' in (run_dir / "summary.json").read_text()


@pytest.mark.parametrize("left", ["checkpoint", "config"])
def test_another_configs_unfinished_run_is_not_replaced(left, tmp_path, capsys):
    """A killed run of another config (its checkpoint), or one killed before its first epoch
    ended (its config.yaml): refused, as it was; --overwrite starts afresh."""
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "metrics.csv").write_text("epoch\n0\n1\n")
    if left == "checkpoint":
        save_checkpoint(run_dir, {"config_hash": "another", "epoch": 1, "rows": []})
        what = "a checkpoint of another config or code, after epoch 1"
    else:
        (run_dir / "config.yaml").write_text("seed: 3\n")
        what = "the files of another run (config.yaml, metrics.csv)"
    before = {f: f.read_bytes() for f in run_dir.iterdir()}
    assert main([*BASE, f"run_dir={run_dir}"]) == 2
    assert f"holds {what}; choose another run_dir, or add --overwrite" in one_line(capsys)
    assert {f: f.read_bytes() for f in run_dir.iterdir()} == before
    assert main([*BASE, f"run_dir={run_dir}", "--overwrite"]) == 0
    assert (run_dir / "summary.json").exists()


def test_files_are_readable_as_the_umask_says(tmp_path):
    import os

    previous = os.umask(0o022)
    try:
        finished(tmp_path / "run")
    finally:
        os.umask(previous)
    modes = {f.name: f.stat().st_mode & 0o777 for f in (tmp_path / "run").iterdir()}
    files = ("config.yaml", "metrics.csv", "summary.json", "policy.pt")
    assert modes == dict.fromkeys(files, 0o644)
