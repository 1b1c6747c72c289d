"""Config composition and bad input: one line, non-zero exit, nothing in run_dir."""

import subprocess
import sys

import pytest

from mpac.config import ConfigError, compose_config
from mpac.train import main


def test_defaults_follow_the_paper():
    cfg = compose_config(["env=pendulum"])
    assert cfg.algo.name == "mpac" and list(cfg.preferences) == ["entropy", "conserve"]
    assert cfg.algo.lr == 1e-4 and cfg.algo.entropy_coef == 0.1 and cfg.env.num_envs == 8
    assert cfg.preferences.entropy.threshold == 2.0 and cfg.preferences.conserve.threshold == 0.03
    atari = compose_config(["env=pong", "scale=paper"])
    assert atari.algo.lr == 7e-4 and atari.env.num_envs == 16
    assert atari.preferences.entropy.threshold == 1.5
    assert atari.budget.epochs * atari.budget.steps_per_epoch * atari.env.num_envs == 10_000_000
    assert list(compose_config(["algo=a2c"]).preferences) == []


def test_overrides_reach_the_config():
    cfg = compose_config(["preferences=[entropy]", "preferences.entropy.threshold=1.5", "seed=7"])
    assert list(cfg.preferences) == ["entropy"] and cfg.preferences.entropy.threshold == 1.5
    assert cfg.seed == 7 and cfg.run_dir.endswith("seed7")


BAD_INPUT = {
    "env=nope": "env/nope",
    "preferences=[entropy,nope]": "unknown preference 'nope'",
    "preferences.entropy.threshold=-1": "threshold must be a number >= 0",
    "seed=abc": "seed",
    "nokey=1": "nokey",
    "+nokey=1": "nokey",
    "scale=huge": "scale 'huge'",
    "device=tpu": "device",
    "preferences.conserve.eta=2": "eta",
}


@pytest.mark.parametrize("override,named", list(BAD_INPUT.items()))
def test_bad_input_exits_with_one_line_and_writes_nothing(override, named, tmp_path, capsys):
    run_dir = tmp_path / "run"
    code = main(["env=cartpole", f"run_dir={run_dir}", override])
    err = capsys.readouterr().err.strip()
    assert code != 0
    assert len(err.splitlines()) == 1, err
    assert named in err
    assert not run_dir.exists()


def test_bad_input_from_the_command_line(tmp_path):
    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "mpac.train", "env=nope", f"run_dir={run_dir}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "nope" in proc.stderr
    assert not run_dir.exists()


def test_config_error_is_raised_not_printed():
    with pytest.raises(ConfigError):
        compose_config(["algo=a2c", "preferences=[entropy]"])


def test_unwritable_or_non_directory_run_dir_is_refused(tmp_path, capsys):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    assert main(["env=cartpole", f"run_dir={a_file}"]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert main(["env=cartpole", "run_dir=/proc/1/mpac-run"]) == 2  # not writable, even as root
    assert "not writable" in capsys.readouterr().err
