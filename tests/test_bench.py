"""The throughput benchmark in a tiny mode: every row and ratio is there (never its timings)."""

from __future__ import annotations

import math

import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

from bench import throughput  # noqa: E402

OURS = ["ours/a2c", "ours/mpac-ec", "ours/mpac-all", "ours/a2c-bf16"]
FLOORS = ["floor/env", "floor/act", "floor/update", "floor/update-bf16", "floor/sum",
          "floor/sum-bf16", "floor/update-mpac-ec", "floor/sum-mpac-ec", "floor/update-mpac-all",
          "floor/sum-mpac-all", "raw/env", "sb3/a2c"]  # fmt: skip


def expected_rows(network: str, suffix: str | None) -> set[str]:
    rows = set(OURS) | set(FLOORS)
    if suffix:
        rows |= {f"{r}{suffix}" for r in OURS}
    if network == "cnn":
        rows.add("floor/update-bf16-cl")
    return rows


def run_tiny(tmp_path, env: str) -> pd.DataFrame:
    throughput.main(["--envs", env, "--repeats", "1", "--updates", "1", "--out", str(tmp_path)])
    for name in ("throughput.csv", "throughput.md", "throughput.json"):
        assert (tmp_path / name).exists()
    return pd.read_csv(tmp_path / "throughput.csv")


def check(table: pd.DataFrame, network: str) -> None:
    assert list(table.columns) == list(throughput.COLUMNS)
    variant = throughput.patch_variant()
    suffix = variant[0] if variant else None
    assert set(table.row) == expected_rows(network, suffix)
    by = table.set_index("row")
    assert (by.sps > 0).all()
    assert (by.cpu_sps > 0).all()
    for row in OURS + ([f"{r}{suffix}" for r in OURS] if suffix else []):
        for ratio in throughput.RATIOS:
            for column in (ratio, f"{ratio}_cpu"):
                assert not math.isnan(by.loc[row, column]), (row, column)
    assert by.loc["ours/a2c", "cost_vs_a2c"] == 1.0


def test_bench_tiny_pendulum(tmp_path):
    check(run_tiny(tmp_path, "pendulum"), "mlp")


@pytest.mark.slow
def test_bench_tiny_pong(tmp_path):
    check(run_tiny(tmp_path, "pong"), "cnn")
