"""Pinned learning curves of short fixed-seed runs (pytest-regressions).

The runs are deterministic, so the tolerances are tight. The returns alone can miss a change
(at this budget A2C on Acrobot scores -500, the time limit, at every evaluation, and a lambda that
never leaves 0 says little), so each run also pins its per-epoch losses, which move with any
change to the algorithm, the envs or the seeding. Their last bits also depend on the instruction
set the libraries pick by CPU, so the tests run under a fixed one (``tests.conftest.FIXED_ISA``),
where one set of curves holds on every x86-64 machine. Regenerate with
``pytest tests/test_regression.py --force-regen`` after an intended change, and say why in the
commit.
"""

import pytest

from tests.conftest import run_training

# Returns are sums of up to 500 rewards; lambdas are ~1e-4-sized sums of SGD steps.
TOLERANCES = {"eval_return_mean": {"atol": 1e-3, "rtol": 1e-6}, "lambda": {"atol": 1e-9}}
LOSSES = ["loss/policy", "loss/value", "loss/entropy"]  # epoch means, O(1e-3 .. 1e3)
LOSS_TOLERANCE = {"atol": 1e-7, "rtol": 1e-6}


@pytest.mark.pinned
@pytest.mark.parametrize("env", ["acrobot", "pendulum"])
@pytest.mark.parametrize("algo", ["a2c", "mpac"])
def test_learning_curve_is_pinned(env, algo, tmp_path, pinned_curves):
    metrics = run_training(
        tmp_path, f"env={env}", f"algo={algo}", "seed=0", "budget.epochs=3",
        "budget.steps_per_epoch=1000", "budget.eval_episodes=3",
    )  # fmt: skip
    columns = ["eval_return_mean"] + [c for c in metrics.columns if c.startswith("lambda/")]
    if algo == "mpac":
        assert {"lambda/entropy", "lambda/conserve"} <= set(columns)
    curves = {c: metrics[c].to_numpy() for c in columns}
    tolerances = {c: TOLERANCES["lambda" if c.startswith("lambda/") else c] for c in columns}
    pinned_curves(curves, tolerances=tolerances)
    losses = {c: metrics[c].to_numpy() for c in LOSSES}
    pinned_curves(losses, tolerances=dict.fromkeys(LOSSES, LOSS_TOLERANCE), part="losses")
