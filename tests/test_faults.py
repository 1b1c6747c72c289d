"""Numerical faults stop the run, name the term and the step, and publish no result."""

import pytest
import torch

from mpac.preferences.entropy import Entropy
from mpac.train import main

ARGS = ["env=cartpole", "algo=mpac", "budget.epochs=1", "budget.steps_per_epoch=50",
        "budget.eval_episodes=1", "progress=none"]  # fmt: skip


def nan_violation(self, batch, out):
    return out.logits.sum(-1) * float("nan")


def nan_gradient_violation(self, batch, out):
    # sqrt(|0|) is 0, a finite loss, but its gradient is 0 * inf = NaN.
    return (out.logits - out.logits.detach()).sum(-1).abs().sqrt()


@pytest.mark.parametrize(
    "violation,named", [(nan_violation, "violation/entropy"),
                        (nan_gradient_violation, "gradient norm")],
)  # fmt: skip
def test_non_finite_term_stops_the_run(violation, named, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(Entropy, "violation", violation)
    run_dir = tmp_path / "run"
    code = main([*ARGS, f"run_dir={run_dir}"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 3
    assert named in err[-1] and "update 1 " in err[-1]
    assert not (run_dir / "summary.json").exists()
    assert not (run_dir / "policy.pt").exists()


def test_finite_check_names_the_first_bad_term():
    from mpac.trainer import NonFiniteError, Trainer

    trainer = Trainer.__new__(Trainer)
    trainer.updates, trainer.env_steps = 41, 4100
    trainer._check_finite({"a": torch.tensor(1.0), "b": torch.tensor(2.0)})
    with pytest.raises(NonFiniteError, match=r"non-finite b at update 42 \(env step 4100\)"):
        trainer._check_finite({"a": torch.tensor(1.0), "b": torch.tensor(float("inf"))})
