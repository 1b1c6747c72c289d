"""Bad input at the command line: one clear line on stderr, exit status 2, nothing written.

Each case runs ``mpac.train.main`` in-process on a tiny Pendulum run; its ``run_dir`` must not
exist afterwards (or, where the case is that ``run_dir`` is a file, be that file unchanged)."""

from pathlib import Path

import pytest
import torch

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
    (["env.num_envs=0"], "env.num_envs must be > 0"),
    (["budget.eval_episodes=0"], "budget.eval_episodes must be > 0"),
    (["budget.epochs=0"], "budget.epochs must be > 0"),
    (["budget.steps_per_epoch=3"], "must be a multiple of algo.n_steps (5)"),
    (["budget.steps_per_epoch=12"], "must be a multiple of algo.n_steps (5)"),
    (["env=nope"], "Could not find 'env/nope'"),
    (["algo=nope"], "Could not find 'algo/nope'"),
    (["precision=fp16"], "precision must be one of fp32, bf16"),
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
    (["preferences.gail.violation=sometimes"], "preferences.gail"),
    (["env.shared_trunk=maybe"], "is not a valid bool"),
]

# Known defects (paper/CHOICES.md, "Known defects"): the seed streams give a run 128 training and
# 128 evaluation env seeds (mpac/seeding.py), but config.py checks these only for > 0, so 129 ends
# in a traceback (the second after config.yaml is written). The fix is in a hashed file, so it
# waits for the next numerics change; strict, so the fix shows here as a failure to unmark.
SEED_STREAM_LIMIT = pytest.mark.xfail(
    raises=ValueError, strict=True, reason="known defect: fixed with the next numerics change"
)
DEFECTS = [
    pytest.param(overrides, f"{key} must be at most 128", marks=SEED_STREAM_LIMIT, id=overrides[0])
    for key, overrides in [
        ("env.num_envs", ["env.num_envs=129"]),
        ("budget.eval_episodes", ["budget.eval_episodes=129"]),
    ]
]


@pytest.mark.parametrize(
    ("overrides", "expected"), [pytest.param(*c, id=" ".join(c[0])) for c in CASES] + DEFECTS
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
    """Issue 20 part 4: one line, not a traceback, wherever torch sees no CUDA device."""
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
