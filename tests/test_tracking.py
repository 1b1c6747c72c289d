"""Experiment tracking (mpac.tracking): the logger key, TensorBoard read back by its own reader,
an offline W&B run that opens no network connection, and the per-update window."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from mpac.config import ConfigError, compose_config, config_hash
from mpac.tracking import UPDATE_WINDOW, Trackers, scalars_of

ROOT = Path(__file__).resolve().parent.parent
SMOKE = ["env=pendulum", "scale=smoke", "threads=1", "progress=none"]


# -- the config key ----------------------------------------------------------------------------


def test_logger_defaults_to_csv_and_takes_one_name(tmp_path):
    assert list(compose_config([*SMOKE, f"run_dir={tmp_path}"]).logger) == ["csv"]
    cfg = compose_config([*SMOKE, f"run_dir={tmp_path}", "logger=tensorboard"])
    assert list(cfg.logger) == ["tensorboard"]


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("[csv,mlflow]", "unknown logger 'mlflow'; known: csv, tensorboard, wandb"),
        ("[csv,csv]", "logger lists csv twice"),
    ],
)
def test_bad_logger_is_one_line(tmp_path, value, message):
    with pytest.raises(ConfigError) as err:
        compose_config([*SMOKE, f"run_dir={tmp_path}", *f"logger={value}".split()])
    assert str(err.value) == message


def test_logger_is_not_part_of_a_runs_identity(tmp_path):
    plain = compose_config([*SMOKE, f"run_dir={tmp_path}"])
    tracked = compose_config([*SMOKE, f"run_dir={tmp_path}", "logger=[csv,tensorboard,wandb]"])
    assert config_hash(plain) == config_hash(tracked)
    assert config_hash(plain, ignore_seed=True) == config_hash(tracked, ignore_seed=True)


# -- the per-update window ---------------------------------------------------------------------


class Recorder:
    def __init__(self):
        self.rows: list[tuple[dict, int]] = []
        self.updates: list[tuple[dict, int]] = []

    def log_row(self, row, step):
        self.rows.append((row, step))

    def log_update(self, scalars, step):
        self.updates.append((scalars, step))

    def close(self):
        pass


def test_updates_are_averaged_over_the_window_at_its_last_step():
    recorder = Recorder()
    trackers = Trackers([recorder])
    for i in range(2 * UPDATE_WINDOW + 3):  # two full windows; the rest waits for more
        trackers.log_update({"loss/policy": float(i)}, step=10 * (i + 1))
    assert [step for _, step in recorder.updates] == [10 * UPDATE_WINDOW, 20 * UPDATE_WINDOW]
    first = sum(range(UPDATE_WINDOW)) / UPDATE_WINDOW
    second = sum(range(UPDATE_WINDOW, 2 * UPDATE_WINDOW)) / UPDATE_WINDOW
    assert [s["update/loss/policy"] for s, _ in recorder.updates] == [first, second]


def test_csv_alone_wants_no_updates(tmp_path):
    from mpac.tracking import open_trackers

    cfg = compose_config([*SMOKE, f"run_dir={tmp_path}"])
    assert not open_trackers(cfg, tmp_path).wants_updates


def test_a_row_loses_only_its_step_and_empty_cells():
    row = {"env_steps": 800, "epoch": 1, "loss/policy": float("nan"), "eval_return_mean": -3.5}
    assert scalars_of(row) == {"epoch": 1.0, "eval_return_mean": -3.5}


# -- a real run: TensorBoard and W&B, with no network ------------------------------------------

INET = re.compile(r"sa_family=AF_INET6?, .*?(?:sin_addr=inet_addr\(\"([^\"]+)\"\)|"
                  r"inet_pton\(AF_INET6, \"([^\"]+)\")")  # fmt: skip
LOCAL = ("127.", "::1", "::ffff:127.")


@pytest.fixture(scope="module")
def tracked_run(tmp_path_factory) -> tuple[Path, str | None]:
    """A Pendulum smoke run with every tracker, in a subprocess; under ``strace`` where it can
    be, which sees every process's connect(), wandb's own service binary's too."""
    pytest.importorskip("tensorboard")  # the optional extra: pip install -e '.[tracking]'
    pytest.importorskip("wandb")
    run_dir = tmp_path_factory.mktemp("tracked") / "run"
    command = [sys.executable, "-m", "mpac.train", *SMOKE, "logger=[csv,tensorboard,wandb]",
               f"run_dir={run_dir}"]  # fmt: skip
    trace = run_dir.parent / "strace.txt"
    strace = shutil.which("strace")
    if strace and subprocess.run([strace, "-o", os.devnull, "true"]).returncode == 0:
        command = [strace, "-f", "-qq", "-e", "trace=connect,sendto,sendmsg", "-o", str(trace),
                   *command]  # fmt: skip
    env = {k: v for k, v in os.environ.items() if not k.startswith("WANDB_")}
    subprocess.run(command, cwd=ROOT, env=env, check=True, capture_output=True, timeout=300)
    return run_dir, trace.read_text() if trace.exists() else None


def test_tensorboard_event_file_reads_back_as_metrics_csv(tracked_run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run_dir, _ = tracked_run
    metrics = pd.read_csv(run_dir / "metrics.csv")
    events = EventAccumulator(str(run_dir / "tensorboard"), size_guidance={"scalars": 0})
    events.Reload()
    tags = set(events.Tags()["scalars"])
    columns = {c for c in metrics.columns if c != "env_steps"}
    assert columns <= tags
    for column in columns:
        logged = {e.step: e.value for e in events.Scalars(column)}
        expected = {int(s): v for s, v in zip(metrics.env_steps, metrics[column], strict=True)
                    if not math.isnan(v)}  # fmt: skip
        assert logged.keys() == expected.keys(), column
        for step, value in expected.items():
            assert logged[step] == pytest.approx(value, rel=1e-6, abs=1e-6), (column, step)
    per_update = {"update/loss/policy", "update/loss/value", "update/loss/entropy",
                  "update/lambda/entropy", "update/violation/conserve"}  # fmt: skip
    assert per_update <= tags
    updates = int(metrics.updates.iloc[-1])
    assert len(events.Scalars("update/loss/policy")) == updates // UPDATE_WINDOW


def test_wandb_leaves_an_offline_run_and_no_network_connection(tracked_run):
    run_dir, trace = tracked_run
    offline = list((run_dir / "wandb").glob("offline-run-*"))
    assert len(offline) == 1 and list(offline[0].glob("run-*.wandb"))
    if trace is None:
        pytest.skip("strace is not available here: connections not checked")
    addresses = [a or b for a, b in INET.findall(trace)]
    assert not [a for a in addresses if not a.startswith(LOCAL)], addresses


def read_events(run_dir: Path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(run_dir / "tensorboard"), size_guidance={"scalars": 0})
    events.Reload()
    return events


def test_a_killed_and_resumed_run_logs_each_point_once(tmp_path):
    """The resumed process purges what the killed one logged past its checkpoint, so each
    metrics row and each update window has one point; a changed logger still resumes."""
    from tests.test_resume import ARGS, kill_mid_epoch, start

    pytest.importorskip("tensorboard")
    run_dir = tmp_path / "run"
    kill_mid_epoch(start(run_dir, *ARGS, "logger=[csv,tensorboard]"), run_dir, after_epoch=2)
    cfg = compose_config([*ARGS, f"run_dir={run_dir}", "progress=none", "logger=tensorboard"])
    from mpac.train import train

    assert train(cfg)["resumed"]
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert list(metrics.epoch) == [0, 1, 2, 3, 4]
    events = read_events(run_dir)
    assert len(list((run_dir / "tensorboard").glob("events.out.tfevents.*"))) == 2
    for column in ("eval_return_mean", "updates", "lambda/entropy"):
        logged = [(e.step, e.value) for e in events.Scalars(column)]
        assert [s for s, _ in logged] == list(metrics.env_steps), column
        assert [v for _, v in logged] == pytest.approx(list(metrics[column]), rel=1e-6), column
    steps = [e.step for e in events.Scalars("update/loss/policy")]
    assert steps == sorted(set(steps))
    assert len(steps) == int(metrics.updates.iloc[-1]) // UPDATE_WINDOW


def test_a_logger_whose_package_is_missing_is_one_line(tmp_path, monkeypatch):
    import mpac.tracking

    monkeypatch.setitem(mpac.tracking.PACKAGES, "wandb", "wandb_not_installed_here")
    with pytest.raises(ConfigError) as err:
        compose_config([*SMOKE, f"run_dir={tmp_path / 'run'}", "logger=[csv,wandb]"])
    assert str(err.value) == ("logger=wandb needs wandb_not_installed_here, which is not "
                              "installed: pip install -e '.[tracking]'")  # fmt: skip
    assert not (tmp_path / "run").exists()


def test_the_peer_learner_is_tracked_by_the_same_driver(tmp_path):
    """One run driver: algo=sb3_a2c gets the same TensorBoard scalars as metrics.csv."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("tensorboard")
    import pandas as pd
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from mpac.train import train

    run_dir = tmp_path / "peer"
    train(compose_config([*SMOKE, "algo=sb3_a2c", f"run_dir={run_dir}",
                          "logger=[csv,tensorboard]"]))  # fmt: skip
    events = EventAccumulator(str(run_dir / "tensorboard")).Reload()
    metrics = pd.read_csv(run_dir / "metrics.csv")
    logged = [e.value for e in events.Scalars("eval_return_mean")]
    assert logged == pytest.approx(metrics["eval_return_mean"].tolist())
