import math
import random

import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf

from mpac.objective import LagrangeMultipliers, PIDLagrangeMultipliers, mpac_loss


def test_multiplier_rises_while_violated_then_falls_to_exactly_zero():
    lam = LagrangeMultipliers({"k": 0.5}, lr=0.1)
    history = []
    for d in [1.5] * 10 + [0.0] * 30:  # violated by 1.0, then satisfied by 0.5
        lam.ascend({"k": d})
        history.append(lam.values["k"])
    rising, falling = history[:10], history[10:]
    assert all(b > a for a, b in zip(rising, rising[1:], strict=False))
    assert abs(rising[-1] - 1.0) < 1e-9  # 10 steps of lr * (1.5 - 0.5)
    assert all(v >= 0.0 for v in history)
    assert falling[-1] == 0.0  # projected, not just small
    assert all(b <= a for a, b in zip(falling, falling[1:], strict=False))


def test_multiplier_never_goes_negative_from_zero():
    lam = LagrangeMultipliers({"a": 1.0, "b": 0.0}, lr=1.0)
    lam.ascend({"a": 0.0, "b": 0.0})
    assert lam.values == {"a": 0.0, "b": 0.0}


def test_mpac_loss_treats_lambda_as_constant():
    """d/dtheta of the Lagrangian is grad(a2c) + sum_k lambda_k grad(E d_k)."""
    theta = torch.tensor([1.0, -2.0], requires_grad=True)
    a2c = (theta**2).sum()
    d = {"x": theta.exp(), "y": theta.abs()}
    loss = mpac_loss(a2c, d, {"x": 0.3, "y": 2.0}, {"x": 0.1, "y": 0.5})
    loss.backward()
    expected = 2 * theta.detach() + 0.3 * theta.detach().exp() / 2 + 2.0 * theta.detach().sign() / 2
    torch.testing.assert_close(theta.grad, expected)
    value = a2c + 0.3 * (d["x"].mean() - 0.1) + 2.0 * (d["y"].mean() - 0.5)
    torch.testing.assert_close(loss, value)


# -- the PID update (algo.multiplier=pid) ------------------------------------------------------
def pid(**gains: float) -> PIDLagrangeMultipliers:
    return PIDLagrangeMultipliers({"k": 1.0}, **{"kp": 0.5, "ki": 0.1, "kd": 2.0, "ema": 0.5,
                                                 **gains})  # fmt: skip


def test_pid_follows_a_sequence_worked_by_hand():
    """Threshold 1, kp 0.5, ki 0.1, kd 2, ema 0.5; each row: d, then I, s, rise, lambda."""
    steps = [  # d     I     s            rise          lambda = max(0, 0.5 s + I + 2 rise)
        (2.0, 0.10, 0.5, 0.5, 0.25 + 0.10 + 1.0),
        (3.0, 0.30, 1.25, 0.75, 0.625 + 0.30 + 1.5),
        (1.5, 0.35, 0.875, 0.0, 0.4375 + 0.35),  # still violated, falling: no D
        (0.0, 0.25, -0.0625, 0.0, -0.03125 + 0.25),  # met: P pulls lambda below I
        (0.0, 0.15, -0.53125, 0.0, 0.0),  # 0.15 - 0.265625 < 0: projected
        (0.0, 0.05, -0.765625, 0.0, 0.0),
        (0.0, 0.0, -0.8828125, 0.0, 0.0),  # I projected at 0, not -0.05
        (2.0, 0.10, 0.05859375, 0.94140625, 0.029296875 + 0.10 + 1.8828125),
    ]  # fmt: skip
    lam = pid()
    for d, integral, smoothed, rise, value in steps:
        lam.ascend({"k": d})
        assert lam.integral["k"] == pytest.approx(integral, abs=1e-12)
        assert lam.smoothed_error["k"] == pytest.approx(smoothed, abs=1e-12)
        assert lam.rise["k"] == pytest.approx(rise, abs=1e-12)
        assert lam.values["k"] == pytest.approx(value, abs=1e-12)
        terms = lam.columns("k")
        assert terms == pytest.approx({"pid_p/k": 0.5 * smoothed, "pid_i/k": integral,
                                       "pid_d/k": 2.0 * rise}, abs=1e-12)  # fmt: skip
        assert lam.values["k"] == max(0.0, sum(terms.values()))


def test_pid_setpoint_aims_below_the_threshold_worked_by_hand():
    """Threshold 1, setpoint 0.8: the error is d - 0.8; kp 0.5, ki 0.1, no D, ema 0.5."""
    lam = pid(kd=0.0, setpoint=0.8)
    for d, integral, smoothed, value in [
        (1.0, 0.02, 0.1, 0.05 + 0.02),  # at the threshold, yet 0.2 above the setpoint
        (0.8, 0.02, 0.05, 0.025 + 0.02),  # at the setpoint: I holds
        (0.6, 0.0, -0.075, 0.0),  # below it: I falls to its projection at 0
    ]:
        lam.ascend({"k": d})
        assert lam.integral["k"] == pytest.approx(integral, abs=1e-12)
        assert lam.smoothed_error["k"] == pytest.approx(smoothed, abs=1e-12)
        assert lam.values["k"] == pytest.approx(value, abs=1e-12)
    with pytest.raises(ValueError, match="setpoint"):
        pid(setpoint=0.0)


def test_pid_cap_clamps_lambda_and_its_integral_worked_by_hand():
    """Threshold 1, kp 0.5, ki 0.1, no D, ema 0.5, setpoint 1, lambda_max 0.2."""
    lam = pid(kd=0.0, lambda_max={"k": 0.2})
    for d, integral, value in [
        (3.0, 0.2, 0.2),  # I 0.2, P 0.5: 0.7 capped at 0.2
        (3.0, 0.2, 0.2),  # I 0.4 clamped at 0.2 (no wind-up past the cap)
        (0.0, 0.1, 0.2),  # met: I 0.1, s 0.25, 0.125 + 0.1 = 0.225, still capped
        (0.0, 0.0, 0.0),  # I 0, s -0.375: P pulls lambda to its projection at 0
    ]:
        lam.ascend({"k": d})
        assert lam.integral["k"] == pytest.approx(integral, abs=1e-12)
        assert lam.values["k"] == pytest.approx(value, abs=1e-12)
    uncapped, capped = pid(), pid(lambda_max={"k": math.inf})
    for d in (2.0, 3.0, 0.5, 0.0, 4.0):
        uncapped.ascend({"k": d})
        capped.ascend({"k": d})
        assert capped.values == uncapped.values  # no cap: the same numbers, bit for bit
    with pytest.raises(ValueError, match="lambda_max must be > 0"):
        pid(lambda_max={"k": 0.0})
    with pytest.raises(ValueError, match="lambda_max names j, not among the preferences k"):
        pid(lambda_max={"j": 1.0})


def test_pid_cap_holds_only_the_preference_it_names():
    two = PIDLagrangeMultipliers({"a": 0.0, "b": 0.0}, kp=0.0, ki=1.0, kd=0.0, ema=0.0,
                                 lambda_max={"a": 0.5})  # fmt: skip
    for _ in range(3):
        two.ascend({"a": 1.0, "b": 1.0})
    assert two.values == {"a": 0.5, "b": 3.0}


def test_pid_lambda_and_integral_never_negative_and_d_only_on_rises():
    rng = random.Random(0)
    lam = PIDLagrangeMultipliers({"a": 0.5, "b": 0.0}, kp=1.0, ki=0.05, kd=3.0, ema=0.9)
    for _ in range(2000):
        before = dict(lam.smoothed_error)
        lam.ascend({"a": rng.uniform(-1, 2), "b": rng.gauss(0, 1)})
        for k in ("a", "b"):
            assert lam.values[k] >= 0.0 and lam.integral[k] >= 0.0
            assert lam.rise[k] == max(0.0, lam.smoothed_error[k] - before[k])
    met = PIDLagrangeMultipliers({"k": 1.0}, kp=1.0, ki=0.1, kd=10.0, ema=0.5, init=0.3)
    for _ in range(10):  # always within, and the smoothed error only falls: no D, lambda to 0
        met.ascend({"k": 0.0})
        assert met.rise["k"] == 0.0
    assert met.values == {"k": 0.0} and met.integral == {"k": 0.0}


def test_pid_with_only_its_integral_is_the_papers_update_bit_for_bit():
    rng = random.Random(1)
    thresholds = {"entropy": 2.0, "conserve": 0.03}
    sgd = LagrangeMultipliers(thresholds, lr=1e-4, init=0.01)
    only_i = PIDLagrangeMultipliers(thresholds, kp=0.0, ki=1e-4, kd=0.0, ema=0.99, init=0.01)
    for _ in range(5000):
        d = {"entropy": rng.uniform(0, 4), "conserve": rng.uniform(0, 0.1)}
        sgd.ascend(d)
        only_i.ascend(d)
        assert only_i.values == sgd.values  # ==, not approx


def test_sgd_multipliers_are_the_formula_and_keep_their_state_dict():
    rng = random.Random(2)
    lam = LagrangeMultipliers({"a": 0.1, "b": 1.0}, lr=1e-4)
    expected = {"a": 0.0, "b": 0.0}
    for _ in range(3000):
        d = {"a": rng.uniform(0, 0.3), "b": rng.uniform(0, 1.5)}
        lam.ascend(d)
        expected = {k: max(0.0, expected[k] + 1e-4 * (d[k] - lam.thresholds[k])) for k in d}
        assert lam.values == expected
    assert lam.state_dict() == expected and lam.columns("a") == {}  # a checkpoint's, as before
    again = LagrangeMultipliers({"a": 0.1, "b": 1.0}, lr=1e-4)
    again.load_state_dict(expected)
    assert again.values == expected


def test_pid_state_goes_through_a_checkpoint_and_continues_exactly(tmp_path):
    rng = random.Random(3)
    seq = [{"a": rng.uniform(0, 2), "b": rng.uniform(0, 2)} for _ in range(200)]
    whole = PIDLagrangeMultipliers({"a": 1.0, "b": 0.5}, kp=0.7, ki=0.01, kd=5.0, ema=0.9)
    for d in seq:
        whole.ascend(d)
    first = PIDLagrangeMultipliers({"a": 1.0, "b": 0.5}, kp=0.7, ki=0.01, kd=5.0, ema=0.9)
    for d in seq[:120]:
        first.ascend(d)
    torch.save(first.state_dict(), tmp_path / "state.pt")
    resumed = PIDLagrangeMultipliers({"a": 1.0, "b": 0.5}, kp=0.7, ki=0.01, kd=5.0, ema=0.9)
    resumed.load_state_dict(torch.load(tmp_path / "state.pt", weights_only=True))
    for d in seq[120:]:
        resumed.ascend(d)
    assert resumed.state_dict() == whole.state_dict()


@pytest.mark.parametrize("gains", [{"kp": -0.1}, {"kd": -1.0}, {"ki": -1e-4}, {"ema": 1.0},
                                   {"ema": -0.1}])  # fmt: skip
def test_pid_refuses_negative_gains(gains):
    with pytest.raises(ValueError):
        pid(**gains)


def test_default_multiplier_is_the_sgd_path_bit_for_bit(tmp_path):
    """algo.multiplier=sgd, said or not: one config (no new keys) and the same metrics."""
    from mpac.config import compose_config, config_hash
    from tests.conftest import TIMING_COLUMNS, run_training

    args = ["env=pendulum", "algo=mpac", "scale=smoke", "seed=0"]
    plain = run_training(tmp_path / "plain", *args)
    said = run_training(tmp_path / "said", *args, "algo.multiplier=sgd")
    pd.testing.assert_frame_equal(plain.drop(columns=TIMING_COLUMNS),
                                  said.drop(columns=TIMING_COLUMNS))  # fmt: skip
    assert not any(c.startswith("pid_") for c in plain.columns)
    configs = [OmegaConf.load(tmp_path / name / "config.yaml") for name in ("plain", "said")]
    assert not {"multiplier", "pid"} & set(configs[0].algo)  # as before the option
    assert OmegaConf.masked_copy(configs[0], [k for k in configs[0] if k != "run_dir"]) == \
        OmegaConf.masked_copy(configs[1], [k for k in configs[1] if k != "run_dir"])
    cfgs = [compose_config([*args, *extra, f"run_dir={tmp_path}/x"])
            for extra in ([], ["algo.multiplier=sgd"], ["+algo.multiplier=sgd"])]  # fmt: skip
    assert len({config_hash(c) for c in cfgs}) == 1

    pid_run = run_training(tmp_path / "pid", *args, "algo.multiplier=pid")
    assert {"pid_p/conserve", "pid_i/conserve", "pid_d/conserve"} <= set(pid_run.columns)
    pid_cfg = compose_config([*args, "algo.multiplier=pid", f"run_dir={tmp_path}/y"])
    assert pid_cfg.algo.multiplier == "pid" and pid_cfg.algo.pid.kp == 250.0
    assert "lambda_max" not in pid_cfg.algo.pid  # only a capped run's config holds its cap
    capped = compose_config([*args, "algo.multiplier=pid", "algo.pid.lambda_max.conserve=10",
                             f"run_dir={tmp_path}/y"])  # fmt: skip
    assert capped.algo.pid.lambda_max == {"conserve": 10.0}
    assert config_hash(capped) != config_hash(pid_cfg)
