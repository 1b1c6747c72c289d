"""What a run leaves in run_dir."""

import json

import torch
import yaml
from omegaconf import OmegaConf

from mpac.identity import code_identity, run_kind
from mpac.runio import file_sha256
from tests.conftest import run_training


def test_run_dir_has_config_metrics_summary_and_checkpoint(tmp_path):
    metrics = run_training(
        tmp_path, "env=pendulum", "algo=mpac", "seed=1", "budget.epochs=2",
        "budget.steps_per_epoch=50", "budget.eval_episodes=2",
    )  # fmt: skip
    required = ["env_steps", "epoch", "wall_s", "sps", "eval_return_mean", "eval_return_std",
                "eval_episodes", "train_return_mean"]  # fmt: skip
    for k in ("entropy", "conserve"):
        required += [f"lambda/{k}", f"violation/{k}", f"threshold/{k}"]
    assert set(required) <= set(metrics.columns)
    assert list(metrics.env_steps) == [0, 400, 800]
    assert (metrics["threshold/entropy"] == 2.0).all()
    config = yaml.safe_load((tmp_path / "config.yaml").read_text())
    assert config["env"]["name"] == "pendulum" and config["seed"] == 1
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["final_score"] == metrics.eval_return_mean.iloc[-1]
    assert summary["env_steps"] == 800 and summary["seed"] == 1
    for key in ("config_hash", "code_version", "wall_s", "versions", "machine"):
        assert summary[key]
    assert {"torch", "gymnasium", "ale-py"} <= set(summary["versions"])
    cfg = yaml.safe_load((tmp_path / "config.yaml").read_text())
    assert summary["code_identity"] == code_identity(run_kind(OmegaConf.create(cfg)))
    for name in ("metrics.csv", "config.yaml"):  # what it wrote, by digest (mpac.runcheck)
        assert summary["files"][name] == file_sha256(tmp_path / name)
    state = torch.load(tmp_path / "policy.pt", weights_only=False)
    assert state["meta"]["n_actions"] == 11 and "policy" in state
    assert not list(tmp_path.glob(".*.tmp"))  # no half-written leftovers

