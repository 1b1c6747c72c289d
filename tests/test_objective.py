import torch

from mpac.objective import LagrangeMultipliers, mpac_loss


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
