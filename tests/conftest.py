"""Shared helpers: run mpac.train in-process on tiny budgets."""

from __future__ import annotations

import os
import platform
import re
import shutil
import tempfile
import warnings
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


def cpu_kind() -> str:
    """The CPU's vendor and the SIMD level torch dispatches to, e.g. ``GenuineIntel_AVX512``.

    A float's last bits depend on them as well as on the code (torch's vector kernels, the BLAS
    and numpy's math each pick code paths by CPU), and a few thousand steps of RL turn those bits
    into visibly different curves: a Pendulum A2C return pinned on an Intel AVX-512 machine came
    out 21 lower on an AMD AVX2 one. So curves are pinned per CPU kind."""
    vendor = platform.machine() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("vendor_id"):
                vendor = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return re.sub(r"\W", "_", f"{vendor}_{torch.backends.cpu.get_cpu_capability()}")


@pytest.fixture
def pinned_curves(request, num_regression, original_datadir) -> Callable[..., None]:
    """``num_regression.check`` against the curves pinned for this CPU kind (see ``cpu_kind``).

    Where none are pinned for it, the test is skipped before it trains, naming the command that
    pins them (``--force-regen`` writes the file, which is then committed). A test may pin a
    second table beside them (``part="losses"``, its own file): where that one is not pinned for
    this CPU, it is left unchecked with a warning that names the same command."""
    test_name = re.sub(r"\W", "_", request.node.name)  # as pytest-regressions names its files
    kind = cpu_kind()
    basename = f"{test_name.rstrip('_')}_{kind}"
    forced = request.config.getoption("force_regen") or request.config.getoption("regen_all")

    def how_to_pin(name: str) -> str:
        return (
            f"pin them with `python -m pytest {request.node.path.name} --force-regen` and "
            f"commit {original_datadir.name}/{name}.csv"
        )

    if not (original_datadir / f"{basename}.csv").exists() and not forced:
        pytest.skip(f"no curves pinned for this CPU ({kind}): {how_to_pin(basename)}")

    def check(curves: dict, tolerances: dict, part: str = "") -> None:
        name = f"{basename}_{part}" if part else basename
        if part and not (original_datadir / f"{name}.csv").exists() and not forced:
            warnings.warn(f"no {part} pinned for this CPU ({kind}), not checked: "
                          f"{how_to_pin(name)}", stacklevel=2)  # fmt: skip
            return
        num_regression.check(curves, basename=name, tolerances=tolerances)

    return check
