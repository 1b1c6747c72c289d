"""Shared helpers: run mpac.train in-process on tiny budgets."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import torch

from mpac.config import compose_config
from mpac.train import train

TIMING_COLUMNS = ["wall_s", "sps"]


@pytest.fixture(autouse=True)
def _one_thread():
    """Tests compare numbers across runs: keep torch on one thread, as training jobs do."""
    torch.set_num_threads(1)


def run_training(run_dir: Path, *overrides: str) -> pd.DataFrame:
    cfg = compose_config([*overrides, f"run_dir={run_dir}", "progress=none"])
    train(cfg)
    return pd.read_csv(run_dir / "metrics.csv")
