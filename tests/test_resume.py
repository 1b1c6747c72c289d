"""Checkpoint and resume: a run killed with SIGKILL mid-epoch continues where it was."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import torch

from mpac.config import compose_config
from tests.conftest import TIMING_COLUMNS, run_training

ARGS = ["env=pendulum", "algo=mpac", "seed=5", "budget.epochs=4", "budget.steps_per_epoch=1000",
        "budget.eval_episodes=2"]  # fmt: skip


def command(run_dir: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "mpac.train", *args, f"run_dir={run_dir}", "progress=none"]


def default_signals() -> None:
    """In the child: Ctrl-C as at a terminal, whatever the test runner ignores."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(run_dir: Path, *args: str) -> subprocess.Popen:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out, err = subprocess.DEVNULL, subprocess.PIPE
    return subprocess.Popen(
        command(run_dir, *args), stdout=out, stderr=err, env=env, preexec_fn=default_signals
    )


def checkpoint_epoch(run_dir: Path) -> int:
    return torch.load(run_dir / "checkpoint.pt", weights_only=True)["epoch"]


def kill_mid_epoch(
    proc: subprocess.Popen, run_dir: Path, after_epoch: int, sig: int = signal.SIGKILL
) -> pd.DataFrame:
    """Signal ``proc`` (SIGKILL) a little after its checkpoint of ``after_epoch``; the rows
    seen then."""
    deadline = time.time() + 240
    while time.time() < deadline:
        # The epoch's metrics row lands before its checkpoint, so wait for the checkpoint itself
        # (written atomically); under load the gap between the two can outlast the sleep below.
        if (run_dir / "checkpoint.pt").exists():
            rows = pd.read_csv(run_dir / "metrics.csv")
            if rows.epoch.max() >= after_epoch and checkpoint_epoch(run_dir) >= after_epoch:
                break
        assert proc.poll() is None, proc.stderr.read().decode()
        time.sleep(0.05)
    time.sleep(0.3)  # into the next epoch
    proc.send_signal(sig)
    proc.wait()
    assert not (run_dir / "summary.json").exists()
    return pd.read_csv(run_dir / "metrics.csv")


def test_sigkill_then_rerun_gives_the_uninterrupted_curve(tmp_path):
    reference = run_training(tmp_path / "whole", *ARGS).drop(columns=TIMING_COLUMNS)

    run_dir = tmp_path / "killed"
    seen = kill_mid_epoch(start(run_dir, *ARGS), run_dir, after_epoch=2)
    checkpoint = torch.load(run_dir / "checkpoint.pt", weights_only=True)
    assert 2 <= checkpoint["epoch"] < 4
    resumed = run_training(run_dir, *ARGS).drop(columns=TIMING_COLUMNS)

    assert list(resumed.epoch) == [0, 1, 2, 3, 4]
    before = seen.drop(columns=TIMING_COLUMNS).iloc[: checkpoint["epoch"] + 1]
    pd.testing.assert_frame_equal(resumed.iloc[: len(before)], before)  # earlier rows unchanged
    # Classic-control envs are snapshotted, so the continuation is identical.
    pd.testing.assert_frame_equal(resumed, reference)
    assert not (run_dir / "checkpoint.pt").exists() and (run_dir / "summary.json").exists()


def test_a_killed_pid_run_resumes_exactly(tmp_path):
    """The PID update's state (integral, smoothed error, last rise) is in the checkpoint: a
    run whose conserve constraint binds (a tiny threshold) and whose P, I and D all move lambda
    continues as if never stopped."""
    args = [*ARGS, "algo.multiplier=pid", "algo.pid.kp=2", "algo.pid.kd=50", "algo.pid.ki=0.1",
            "preferences.conserve.threshold=1e-5"]  # fmt: skip
    reference = run_training(tmp_path / "whole", *args).drop(columns=TIMING_COLUMNS)
    assert (reference["lambda/conserve"].iloc[1:] > 0).all()
    assert (reference["pid_d/conserve"].iloc[1:] > 0).any()
    run_dir = tmp_path / "killed"
    seen = kill_mid_epoch(start(run_dir, *args), run_dir, after_epoch=1)
    checkpoint = torch.load(run_dir / "checkpoint.pt", weights_only=True)
    assert 1 <= checkpoint["epoch"] < 4
    state = checkpoint["trainer"]["multipliers"]
    assert set(state) == {"values", "integral", "smoothed_error", "rise"}
    resumed = run_training(run_dir, *args).drop(columns=TIMING_COLUMNS)
    before = seen.drop(columns=TIMING_COLUMNS).iloc[: checkpoint["epoch"] + 1]
    pd.testing.assert_frame_equal(resumed.iloc[: len(before)], before)
    pd.testing.assert_frame_equal(resumed, reference)


@pytest.mark.parametrize(
    ("sig", "status", "said"),
    [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")],
)
def test_ctrl_c_or_sigterm_is_one_line_and_the_same_command_resumes(sig, status, said, tmp_path):
    reference = run_training(tmp_path / "whole", *ARGS).drop(columns=TIMING_COLUMNS)
    run_dir = tmp_path / "run"
    proc = start(run_dir, *ARGS)
    kill_mid_epoch(proc, run_dir, after_epoch=1, sig=sig)
    epoch = checkpoint_epoch(run_dir)
    assert proc.returncode == status and 1 <= epoch < 4
    assert proc.stderr.read().decode().splitlines() == [
        f"mpac.train: {said} after epoch {epoch} of 4 ({run_dir / 'checkpoint.pt'} holds it); "
        "the same command resumes from there"
    ]
    again = subprocess.run(command(run_dir, *ARGS), capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    resumed = pd.read_csv(run_dir / "metrics.csv").drop(columns=TIMING_COLUMNS)
    pd.testing.assert_frame_equal(resumed, reference)


def test_checkpoint_of_another_config_is_not_resumed(tmp_path):
    run_dir = tmp_path / "run"
    seen = kill_mid_epoch(start(run_dir, *ARGS), run_dir, after_epoch=1)
    assert len(seen) >= 2
    other = run_training(run_dir, *ARGS[:-1], "budget.eval_episodes=3")
    assert list(other.epoch) == [0, 1, 2, 3, 4] and (other.eval_episodes == 3).all()


@pytest.mark.parametrize("game, algo", [("pong", "mpac"), ("seaquest", "sb3_a2c")])
def test_atari_resume_continues_with_every_row(game, algo, tmp_path):
    """ALE emulators cannot be snapshotted: the resumed run re-seeds, and keeps every row (SB3's
    too: the medium peer check's runs outlast a session)."""
    if algo == "sb3_a2c":
        pytest.importorskip("stable_baselines3")
    args = [f"env={game}", f"algo={algo}", "budget.epochs=3", "budget.steps_per_epoch=50",
            "budget.eval_episodes=2", "budget.eval_max_steps=30"]  # fmt: skip
    run_dir = tmp_path / "run"
    seen = kill_mid_epoch(start(run_dir, *args), run_dir, after_epoch=1)
    checkpoint = torch.load(run_dir / "checkpoint.pt", weights_only=True)
    resumed = run_training(run_dir, *args)
    assert list(resumed.epoch) == [0, 1, 2, 3]
    assert list(resumed.env_steps) == [0, 800, 1600, 2400]
    n = checkpoint["epoch"] + 1
    pd.testing.assert_frame_equal(resumed.iloc[:n], seen.iloc[:n])


def test_a_killed_peer_run_resumes_exactly(tmp_path):
    """algo=sb3_a2c runs through the same driver: SB3's state, our envs' and the RNGs are
    checkpointed, so on Pendulum the resumed curve is the uninterrupted one."""
    pytest.importorskip("stable_baselines3")
    args = ["env=pendulum", "algo=sb3_a2c", *ARGS[2:]]
    reference = run_training(tmp_path / "whole", *args).drop(columns=TIMING_COLUMNS)
    run_dir = tmp_path / "killed"
    seen = kill_mid_epoch(start(run_dir, *args), run_dir, after_epoch=2)
    epoch = checkpoint_epoch(run_dir)
    assert 2 <= epoch < 4
    resumed = run_training(run_dir, *args).drop(columns=TIMING_COLUMNS)
    before = seen.drop(columns=TIMING_COLUMNS).iloc[: epoch + 1]
    pd.testing.assert_frame_equal(resumed.iloc[: len(before)], before)
    pd.testing.assert_frame_equal(resumed, reference)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["resumed"] and not (run_dir / "checkpoint.pt").exists()


class _Evil:
    """Unpickling it would create ``path``: code a checkpoint must not get to run."""

    def __init__(self, path: Path):
        self.path = path

    def __reduce__(self):
        return (Path.touch, (self.path,))


def test_a_checkpoint_carrying_an_object_is_refused_and_the_run_starts_afresh(tmp_path, capfd):
    from mpac.runfiles import REFUSED, load_checkpoint

    run_dir, marker = tmp_path / "run", tmp_path / "pwned"
    run_dir.mkdir()
    (run_dir / "metrics.csv").write_text("epoch\n0\n")  # an earlier run's rows
    evil = {"config_hash": "x", "epoch": 1, "trainer": _Evil(marker)}
    torch.save(evil, run_dir / "checkpoint.pt")

    assert load_checkpoint(run_dir, "x") is None
    message = capfd.readouterr().err.strip()
    assert len(message.splitlines()) == 1 and "refusing checkpoint" in message, message
    assert not marker.exists()  # nothing ran
    assert (run_dir / "metrics.csv").read_text() == "epoch\n0\n"  # nothing lost, yet
    assert (run_dir / REFUSED).exists() and not (run_dir / "checkpoint.pt").exists()

    torch.save({"config_hash": "x", "trainer": _Evil(marker)}, run_dir / "checkpoint.pt")
    args = [*ARGS[:3], "budget.epochs=1", "budget.steps_per_epoch=200", "budget.eval_episodes=2"]
    afresh = run_training(run_dir, *args).drop(columns=TIMING_COLUMNS)
    assert not marker.exists() and "refusing checkpoint" in capfd.readouterr().err
    pd.testing.assert_frame_equal(
        afresh, run_training(tmp_path / "clean", *args).drop(columns=TIMING_COLUMNS)
    )


@pytest.mark.parametrize("env_name", ["pendulum", "cartpole", "acrobot"])
def test_env_state_loads_without_objects_and_continues_exactly(env_name, tmp_path):
    """An env's snapshot goes through a weights_only checkpoint and steps on identically."""
    import numpy as np

    from mpac.envs import make_train_env
    from mpac.runfiles import load_checkpoint, save_checkpoint

    cfg = compose_config([f"env={env_name}", "algo=a2c", f"run_dir={tmp_path}"])
    env, twin = make_train_env(cfg.env), make_train_env(cfg.env)
    env.reset(list(range(cfg.env.num_envs)))
    twin.reset([99] * cfg.env.num_envs)
    rng = np.random.default_rng(0)
    for _ in range(250):  # past a time limit or two
        env.step(rng.integers(env.spec.n_actions, size=env.num_envs))
    save_checkpoint(tmp_path, {"config_hash": "h", "env": env.get_state()})
    twin.set_state(load_checkpoint(tmp_path, "h")["env"])
    for _ in range(300):
        actions = rng.integers(env.spec.n_actions, size=env.num_envs)
        a, b = env.step(actions), twin.step(actions)
        np.testing.assert_array_equal(a.obs, b.obs)
        np.testing.assert_array_equal(a.reward, b.reward)
        assert a.episode_returns == b.episode_returns
