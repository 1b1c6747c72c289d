"""Whether the multipliers hold their constraints (mpac/report/holding.py), on synthetic runs
whose settle epochs and ratios are known by construction."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from mpac.report.holding import gail_by_lambda, holds
from mpac.report.runs import Run

EPOCHS = 10


def run(seed: int, violation: list[float], lam: list[float] | None = None, pref: str = "conserve",
        threshold: float = 0.1) -> Run:  # fmt: skip
    """Epoch 0 (no update yet), then EPOCHS epochs of ``violation``; entropy term 1, |L_pi| 2."""
    lam = lam or [1.0] * EPOCHS
    m = pd.DataFrame({"env_steps": np.arange(EPOCHS + 1) * 100, "epoch": np.arange(EPOCHS + 1),
                      f"violation/{pref}": [np.nan, *violation], f"lambda/{pref}": [0.0, *lam],
                      f"threshold/{pref}": threshold, "loss/entropy": 10.0,
                      "loss/policy": -2.0})  # fmt: skip
    return Run(seed, Path(f"/seed{seed}"), m, {})


def test_a_constraint_settles_after_its_last_epoch_outside_threshold_plus_tolerance():
    early = run(0, [0.5, 0.2, *[0.105] * 8])  # within 0.11 from epoch 3
    late = run(1, [0.5] * 5 + [0.05] * 5)  # within from epoch 6: after 20% of 10 epochs
    never = run(2, [0.05] * 9 + [0.2])  # outside at the end: not settled
    met = run(3, [0.05] * EPOCHS)  # never violated
    found = holds([early, late, never, met], "conserve")
    assert found["violated"] == 3 and found["never_settled"] == 1
    assert found["settled_by"] == 0  # epoch 3 > 20% of 10 epochs
    assert found["settled"] == 4.5  # the median of 3 and 6
    assert found["within_share"] == pytest.approx((8 + 5 + 9 + 10) / 40)
    assert holds([run(0, [0.5, 0.1, *[0.05] * 8])], "conserve")["settled_by"] == 1  # epoch 2
    # lambda * d against the entropy term (0.1 H = 1) and |L_pi| = 2: means over epochs
    assert found["entropy"] == pytest.approx(np.mean(np.mean(
        [r.metrics["violation/conserve"][1:] for r in (early, late, never, met)], axis=0)))
    assert found["policy"] == pytest.approx(found["entropy"] / 2)


def test_gails_violation_is_tabled_by_its_lambda():
    lam = [0.05, 0.5, 5.0, 50.0, 500.0] * 2
    violation = [0.1, 0.1, 0.3, 1.0, 2.0] * 2  # over threshold 0.1: 1, 1, 3, 10, 20
    group = SimpleNamespace(runs={0: run(0, violation, lam, pref="gail")})
    rows = gail_by_lambda({"pid": [group]})
    assert [r["label"] for r in rows] == ["0 to 0.1", "0.1 to 1", "1 to 10", "10 to 100",
                                          "100 and above"]  # fmt: skip
    assert [r["pid"]["median"] for r in rows] == pytest.approx([1, 1, 3, 10, 20])
    assert [r["pid"]["epochs"] for r in rows] == [2] * 5
    assert [r["pid"]["within"] for r in rows] == [1, 1, 0, 0, 0]


def test_gail_at_fixed_weights_is_tabled_weight_by_weight():
    from mpac.report.holding import FIXED, fixed_weights

    def group(lam: float, violation: list[float]) -> SimpleNamespace:
        runs = {s: run(s, violation, [lam] * EPOCHS, pref="gail") for s in (0, 1)}
        return SimpleNamespace(runs=runs, n=2, seeds=(0, 1),
                               variant=SimpleNamespace(label=f"lambda {lam}"))  # fmt: skip

    groups = {("pendulum", "heavy"): group(10.0, [0.5] * EPOCHS),  # never within
              ("pendulum", "light"): group(0.1, [0.5] * 5 + [0.05] * 5)}  # within from epoch 6
    ctx = SimpleNamespace(plan=SimpleNamespace(sweeps={FIXED: None}), runsets={FIXED: groups})
    light, heavy = fixed_weights(ctx)  # by weight
    assert (light["lambda"], heavy["lambda"]) == (0.1, 10.0)
    assert light["within_share"] == 0.5 and light["violated"] == 2 and light["settled"] == 6
    assert light["settled_by"] == 0 and light["never_settled"] == 0
    assert heavy["within_share"] == 0 and heavy["never_settled"] == 2
    assert heavy["median"] == pytest.approx(5.0) and light["median"] == pytest.approx(2.75)
    groups[("pendulum", "light")].n = 1  # a run missing: no table yet
    assert fixed_weights(ctx) is None


def test_the_capped_arms_are_held_constraint_by_constraint():
    from mpac.report.holding import CAPPED, capped

    def both(seed: int, conserve: list[float]) -> Run:
        gail = run(seed, [0.5] * EPOCHS, [1.0] * EPOCHS, pref="gail").metrics  # never within
        m = run(seed, conserve).metrics.join(gail.filter(like="/gail"))
        return Run(seed, Path(f"/seed{seed}"), m, {})

    settles = [0.5, *[0.05] * (EPOCHS - 1)]  # within from epoch 2: by 20% of 10 epochs
    group = SimpleNamespace(runs={s: both(s, settles if s < 4 else [0.5] * EPOCHS)
                                  for s in range(5)}, n=5, seeds=tuple(range(5)),
                            variant=SimpleNamespace(label="arm", preferences=["conserve", "gail"],
                                                    ))  # fmt: skip
    ctx = SimpleNamespace(plan=SimpleNamespace(sweeps={CAPPED: None}),
                          runsets={CAPPED: {("pendulum", "arm"): group}})  # fmt: skip
    found = capped(ctx)
    conserve, gail = found["rows"]
    assert (conserve["preference"], conserve["settled_by"], conserve["held"]) == \
        ("conserve", 4, True)
    assert (gail["preference"], gail["never_settled"], gail["held"]) == ("gail", 5, False)
    assert found["others_held"] == [1, 1] and found["lambda_gail_max"] == 1.0
    group.runs[4] = both(4, [0.5] * (EPOCHS - 1) + [0.05])  # settles at epoch 10: still 4 by 20%
    assert capped(ctx)["others_held"] == [1, 1]
    group.runs[3] = both(3, [0.5] * EPOCHS)  # 3 of 5: not held
    assert capped(ctx)["others_held"] == [0, 1]
    group.n = 4  # a run missing: no table yet
    assert capped(ctx) is None
