"""The throughput benchmark in a tiny mode: every row and ratio is there (never its timings)."""

from __future__ import annotations

import math

import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

from bench import throughput  # noqa: E402

OURS = ["ours/a2c", "ours/mpac-ec", "ours/mpac-all", "ours/a2c-bf16", "ours/a2c-fp32",
        "ours/a2c-foreach-adam", f"ours/a2c@{throughput.BASELINE_TAG}"]  # fmt: skip
WITH_FLOOR = ["ours/a2c", "ours/mpac-ec", "ours/mpac-all", "ours/a2c-bf16"]
# Pong's rows under oneDNN held to AVX2, in a process of their own
ISA_ROWS = {"ours/a2c", "ours/mpac-ec", "ours/a2c-fp32", "ours/a2c-bf16",
            "ours/a2c-bf16-fp32-acting", "ours/a2c-fp32-nchw", "sb3/a2c-user"}  # fmt: skip
FLOORS = ["floor/env", "floor/act", "floor/update", "floor/update-bf16", "floor/sum",
          "floor/sum-bf16", "floor/update-mpac-ec", "floor/sum-mpac-ec", "floor/update-mpac-all",
          "floor/sum-mpac-all", "raw/env", "sb3/a2c", "sb3/a2c-user"]  # fmt: skip


def expected_rows(network: str) -> set[str]:
    rows = set(OURS) | set(FLOORS)
    if network == "cnn":
        rows |= {"floor/update-bf16-cl", "ours/a2c-overlap", "ours/a2c-bf16-fp32-acting",
                 "ours/a2c-fp32-nchw"}
    return rows


def run_tiny(tmp_path, env: str, *extra: str) -> pd.DataFrame:
    throughput.main(["--envs", env, "--repeats", "1", "--updates", "1", "--out", str(tmp_path),
                     *extra])  # fmt: skip
    for name in ("throughput.csv", "throughput.md", "throughput.json"):
        assert (tmp_path / name).exists()
    return pd.read_csv(tmp_path / "throughput.csv")


def check(table: pd.DataFrame, network: str) -> None:
    assert list(table.columns) == list(throughput.COLUMNS)
    if network == "cnn":
        isa = table[table.env == "pong@AVX2"]
        assert set(isa.row) == ISA_ROWS
        assert not isa.set_index("row")["vs_sb3_user"].drop("sb3/a2c-user").isna().any()
        table = table[table.env != "pong@AVX2"]
    assert set(table.row) == expected_rows(network)
    by = table.set_index("row")
    assert (by.sps > 0).all()
    assert (by.cpu_sps > 0).all()
    for row in set(expected_rows(network)) - set(FLOORS) - {"floor/update-bf16-cl"}:
        for ratio in throughput.RATIOS:
            if ratio == "vs_floor" and row not in WITH_FLOOR:  # the switch rows have none
                continue
            for column in (ratio, f"{ratio}_cpu"):
                assert not math.isnan(by.loc[row, column]), (row, column)
    assert by.loc["ours/a2c", "cost_vs_a2c"] == 1.0


def test_bench_tiny_pendulum(tmp_path):
    check(run_tiny(tmp_path, "pendulum"), "mlp")


@pytest.mark.slow
def test_bench_tiny_pong(tmp_path):
    # 4 envs, not 16: every row is still built and timed, at about a third of the cost
    check(run_tiny(tmp_path, "pong", "--num-envs", "4"), "cnn")


@pytest.mark.parametrize(
    "args, phrase",
    [
        (["--repeats", "x"], "argument --repeats: invalid int value: 'x'"),
        (["--threads", "0"], "--threads must be at least 1, not 0"),
        (["--seconds", "-1"], "--seconds must be > 0"),
        (["--envs", "pendulum,nope"], "--envs nope: Could not find 'env/nope'"),
        (["--envs", "pendulum", "--num-envs", "200"], "env.num_envs must be at most 128"),
        (["--envs", "pendulum", "--out", "{file}"], "exists and is not a directory"),
        (["--envs", "pendulum", "--baseline", "no-such-tag"], "--baseline no-such-tag: cannot"),
    ],
)
def test_a_mistake_is_one_line_and_exit_2_before_anything_runs(args, phrase, tmp_path, capsys):
    file = tmp_path / "a_file"
    file.write_text("mine")
    args = [a.format(file=file) for a in args]
    quick = ["--out", str(tmp_path / "out"), "--repeats", "1", "--updates", "1", "--no-demos"]
    with pytest.raises(SystemExit) as exit_:
        throughput.main([*quick, *args])  # the last of an option given twice counts
    err = capsys.readouterr().err.strip()
    assert exit_.value.code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("bench.throughput: error: ") and phrase in err, err
    assert sorted(tmp_path.iterdir()) == [file] and file.read_text() == "mine"
