"""Which settings decide a pinned curve's bits: one short run under several instruction sets.

    python -m bench.pins [--settings all]

Runs the Pendulum A2C run that ``tests/test_regression.py`` pins (3 epochs of 1,000 steps,
seed 0, one thread), each in a process of its own under one setting of the libraries' CPU
dispatch, and prints a digest of its evaluation returns and per-epoch losses beside its last
return. Settings that give one digest compute the same bits; the fixed set
(``tests/conftest.py::FIXED_ISA``) is what the pins are made under, and each variation of it
shows what it holds fixed.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from mpac.runio import atomic_write, machine_info

ROOT = Path(__file__).resolve().parent.parent
RUN = ["env=pendulum", "algo=a2c", "seed=0", "budget.epochs=3", "budget.steps_per_epoch=1000",
       "budget.eval_episodes=3", "threads=1", "device=cpu", "progress=none"]  # fmt: skip
COLUMNS = ["eval_return_mean", "loss/policy", "loss/value", "loss/entropy"]


def numpy_dispatch() -> str:
    """NumPy's dispatched SIMD paths this CPU has, to switch off (it refuses one it lacks)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return " ".join(name for name in __cpu_dispatch__ if __cpu_features__.get(name))


def settings() -> dict[str, dict[str, str]]:
    fixed = {"ATEN_CPU_CAPABILITY": "default", "MKL_CBWR": "COMPATIBLE"}
    return {
        "this CPU's own": {},
        "ATEN_CPU_CAPABILITY=avx2": {"ATEN_CPU_CAPABILITY": "avx2"},
        "ATEN_CPU_CAPABILITY=default": {"ATEN_CPU_CAPABILITY": "default"},
        "MKL_CBWR=COMPATIBLE": {"MKL_CBWR": "COMPATIBLE"},
        "MKL_CBWR=AVX2": {"MKL_CBWR": "AVX2"},
        "fixed: ATEN default + MKL COMPATIBLE": fixed,
        "fixed + ONEDNN_MAX_CPU_ISA=SSE41": {**fixed, "ONEDNN_MAX_CPU_ISA": "SSE41"},
        "fixed + NumPy dispatch off": {**fixed, "NPY_DISABLE_CPU_FEATURES": numpy_dispatch()},
        "fixed, ATen at avx2": {**fixed, "ATEN_CPU_CAPABILITY": "avx2"},
    }


def digest(env: dict[str, str], folder: Path) -> tuple[str, float]:
    subprocess.run([sys.executable, "-m", "mpac.train", *RUN, f"run_dir={folder}"], cwd=ROOT,
                   env={**os.environ, **env}, check=True, capture_output=True)  # fmt: skip
    metrics = pd.read_csv(folder / "metrics.csv")[COLUMNS]
    return hashlib.sha256(metrics.to_numpy().tobytes()).hexdigest()[:12], metrics.iloc[-1, 0]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench" / "pins.md")
    args = parser.parse_args(argv)
    machine = machine_info()
    lines = [f"# {__doc__.splitlines()[0]}", "",
             f"`python -m bench.pins`, on {machine['cpu_model']} ({machine['simd']}), "
             f"{datetime.now(UTC).date()}", "",
             "| setting | digest of returns and losses | last return |",
             "|---|---|---:|"]  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="mpac-pins-") as tmp:
        for i, (name, env) in enumerate(settings().items()):
            value, last = digest(env, Path(tmp) / str(i))
            lines.append(f"| {name} | `{value}` | {last:.4f} |")
            print(lines[-1], flush=True)
    atomic_write(args.out, lambda f: f.write("\n".join(lines) + "\n"))


if __name__ == "__main__":
    main()
