"""Shared helpers: run mpac.train in-process on tiny budgets."""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
import torch

from mpac.config import compose_config
from mpac.plan.usercache import CACHE_DIR_VARIABLE
from mpac.train import train

TIMING_COLUMNS = ["wall_s", "sps"]


def pytest_configure(config) -> None:
    """One cache of plan-time variant checks (mpac/plan/check.py) for the whole session, its
    xdist workers included (they inherit the environment), and not the user's own: the tests'
    clones and copies share its verdicts, as a user's checkouts do. CI sets its own."""
    if os.environ.get(CACHE_DIR_VARIABLE):
        return
    folder = tempfile.mkdtemp(prefix="mpac-cache-")
    os.environ[CACHE_DIR_VARIABLE] = folder
    config.add_cleanup(lambda: shutil.rmtree(folder, ignore_errors=True))


@pytest.fixture(autouse=True)
def _one_thread():
    """Tests compare numbers across runs: keep torch on one thread, as training jobs do."""
    torch.set_num_threads(1)


def run_training(run_dir: Path, *overrides: str) -> pd.DataFrame:
    cfg = compose_config([*overrides, f"run_dir={run_dir}", "progress=none"])
    train(cfg)
    return pd.read_csv(run_dir / "metrics.csv")


# What a float's last bits depend on beyond the code: torch's vector kernels, MKL's BLAS, oneDNN
# and NumPy's math each pick code paths by CPU, and a few thousand steps of RL turn those bits
# into visibly different curves (a Pendulum A2C return came out -1655.39 on an Intel AVX-512
# machine and -1676.40 on AMD ones). Held to one instruction set, every x86-64 CPU computes the
# same bits, so one set of pinned curves holds everywhere: tests marked ``pinned`` run in a
# pytest of their own under FIXED_ISA (environment variables that the libraries read when they
# load, hence a process of its own).
FIXED_ISA = {
    "ATEN_CPU_CAPABILITY": "default",  # torch's kernels without runtime SIMD dispatch
    "MKL_CBWR": "COMPATIBLE",  # MKL's reproducible path, the same on Intel and AMD
    "ONEDNN_MAX_CPU_ISA": "SSE41",  # oneDNN's smallest x86-64 instruction set
    "MPAC_FIXED_ISA": "1",  # this process is the pinned tests' own
}
PINNED_ARCHITECTURES = ("x86_64", "AMD64")


def fixed_isa_environment() -> dict[str, str]:
    """This process's environment with :data:`FIXED_ISA`, and NumPy's dispatched SIMD paths
    that this CPU has switched off (NumPy refuses to disable one it lacks)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    present = [name for name in __cpu_dispatch__ if __cpu_features__.get(name)]
    return {**os.environ, **FIXED_ISA, "NPY_DISABLE_CPU_FEATURES": " ".join(present)}


def under_fixed_isa() -> bool:
    return all(os.environ.get(k) == v for k, v in FIXED_ISA.items())


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function) -> bool | None:
    """A ``pinned`` test, outside the fixed instruction set, runs again in a pytest under it
    (demonstrations, training and the comparison alike) and passes or fails as that one does."""
    if pyfuncitem.get_closest_marker("pinned") is None or under_fixed_isa():
        return None
    arch = platform.machine()
    if arch not in PINNED_ARCHITECTURES:
        pytest.fail(f"the curves are pinned for x86-64 under a fixed instruction set; on "
                    f"{arch} their bits cannot hold: check this machine's curves by hand",
                    pytrace=False)  # fmt: skip
    config = pyfuncitem.config
    regen = ["--force-regen"] if config.getoption("force_regen") else []
    command = [sys.executable, "-m", "pytest", "-q", "-n", "0", "-p", "no:cacheprovider",
               "--no-header", *regen, pyfuncitem.nodeid]  # fmt: skip
    result = subprocess.run(command, cwd=config.rootpath, env=fixed_isa_environment(),
                            capture_output=True, text=True)  # fmt: skip
    if result.returncode:
        tail = "\n".join((result.stdout + result.stderr).strip().splitlines()[-40:])
        fixed = " ".join(f"{k}={v}" for k, v in FIXED_ISA.items())
        pytest.fail(f"under the fixed instruction set ({fixed}):\n{tail}", pytrace=False)
    return True


@pytest.fixture
def pinned_curves(request, num_regression, original_datadir) -> Callable[..., None]:
    """``num_regression.check`` against the pinned curves (one set for every x86-64 CPU: the test
    runs under :data:`FIXED_ISA`). A test may pin a second table beside them (``part="losses"``,
    its own file). Missing pins fail, naming the command that writes them (``--force-regen``),
    which are then committed."""
    test_name = re.sub(r"\W", "_", request.node.name).rstrip("_")  # as pytest-regressions does

    def check(curves: dict, tolerances: dict, part: str = "") -> None:
        if not under_fixed_isa():
            pytest.fail("a pinned-curve test must be marked pinned, to run under the fixed "
                        "instruction set", pytrace=False)  # fmt: skip
        name = f"{test_name}_{part}" if part else test_name
        num_regression.check(curves, basename=name, tolerances=tolerances)

    return check
