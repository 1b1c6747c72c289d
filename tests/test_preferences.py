import math

import pytest
import torch
from torch.distributions import Categorical, kl_divergence

from mpac.networks import ActorCritic
from mpac.preferences import REGISTRY
from mpac.preferences.conserve import categorical_kl, polyak_update
from mpac.preferences.entropy import kl_to_uniform


def test_kl_to_uniform_is_log_actions_minus_entropy():
    torch.manual_seed(0)
    logits = torch.randn(64, 11) * 3
    got = kl_to_uniform(logits)
    pi = Categorical(logits=logits)
    uniform = Categorical(logits=torch.zeros_like(logits))
    torch.testing.assert_close(got, math.log(11) - pi.entropy())
    torch.testing.assert_close(got, kl_divergence(pi, uniform))
    assert (got >= -1e-6).all()
    torch.testing.assert_close(kl_to_uniform(torch.zeros(3, 5)), torch.zeros(3))


def test_conserve_kl_matches_torch_distributions():
    torch.manual_seed(1)
    p, q = torch.randn(32, 6), torch.randn(32, 6)
    expected = kl_divergence(Categorical(logits=p), Categorical(logits=q))
    torch.testing.assert_close(categorical_kl(p, q), expected)
    torch.testing.assert_close(categorical_kl(p, p), torch.zeros(32), atol=1e-6, rtol=0)


def test_polyak_update_on_tensors():
    torch.manual_seed(2)
    source, target = torch.nn.Linear(3, 2), torch.nn.Linear(3, 2)
    before = [t.detach().clone() for t in target.parameters()]
    polyak_update(target, source, eta=0.25)
    for t, s, b in zip(target.parameters(), source.parameters(), before, strict=True):
        torch.testing.assert_close(t, 0.25 * s + 0.75 * b)
    polyak_update(target, source, eta=1.0)
    for t, s in zip(target.parameters(), source.parameters(), strict=True):
        torch.testing.assert_close(t, s)


def test_conserve_copy_is_frozen_and_follows_the_policy():
    from mpac.envs import EnvSpec
    from mpac.preferences import PreferenceContext, build_preference

    policy = ActorCritic("mlp", (3,), 4)
    ctx = PreferenceContext(
        EnvSpec("x", (3,), "float32", 4), None, policy, torch.device("cpu"), 0.99
    )
    conserve = build_preference("conserve", {"threshold": 0.03, "eta": 0.5}, ctx)
    assert not [p for p in conserve.parameters() if p.requires_grad]
    with torch.no_grad():
        for p in policy.parameters():
            p.add_(1.0)
    old = [p.clone() for p in conserve.previous.parameters()]
    conserve.after_update(policy)
    for new, o, p in zip(conserve.previous.parameters(), old, policy.parameters(), strict=True):
        torch.testing.assert_close(new, 0.5 * o + 0.5 * p)


def test_preferences_are_discovered_by_name():
    assert {"entropy", "conserve"} <= set(REGISTRY)


def test_torque_violation_is_the_expected_abs_torque_of_the_policy():
    """Pendulum's 11 torques are -2, -1.6, ..., 2: a uniform policy spends 12/11 on average."""
    from omegaconf import OmegaConf

    from mpac.envs import EnvSpec
    from mpac.networks import PolicyOutput
    from mpac.preferences import PreferenceContext, build_preference

    policy = ActorCritic("mlp", (3,), 11)
    env_cfg = OmegaConf.create({"torque_bins": 11})
    ctx = PreferenceContext(
        EnvSpec("Pendulum-v1", (3,), "float32", 11), env_cfg, policy, torch.device("cpu"), 0.99
    )
    torque = build_preference("torque", {"threshold": 1.0}, ctx)
    assert REGISTRY["torque"].needs_demonstrations is False
    logits = torch.zeros(4, 11)
    logits[1, 10] = logits[2, 5] = 50.0  # all but surely full torque; all but surely none
    logits[3, [0, 9]] = 50.0  # -2 and +1.6, half each: 1.8
    out = PolicyOutput(logits.requires_grad_(), torch.zeros(4), torch.zeros(4, 1))
    d = torque.violation(None, out)
    torch.testing.assert_close(d, torch.tensor([12 / 11, 2.0, 0.0, 1.8]))
    d.sum().backward()  # differentiable in the policy's logits
    assert logits.grad.abs().sum() > 0
    cartpole = PreferenceContext(
        EnvSpec("CartPole-v1", (4,), "float32", 2), OmegaConf.create({}), policy, "cpu", 0.99
    )
    with pytest.raises(ValueError, match="torque_bins"):
        build_preference("torque", {"threshold": 1.0}, cartpole)


def test_only_the_demonstration_preferences_need_demonstrations():
    needs = {name for name, cls in REGISTRY.items() if cls.needs_demonstrations}
    assert needs == {"reference", "gail"}


def test_conserve_violation_of_a_policy_against_itself_is_zero_under_bf16_autocast():
    """The trainer's own path on ALE (bf16, channels-last Nature CNN, logits cast to fp32): with
    the previous policy equal to the policy, the conserve violation must be exactly 0."""
    import types

    from mpac.envs import EnvSpec
    from mpac.preferences import PreferenceContext, build_preference

    torch.manual_seed(0)
    policy = ActorCritic("cnn", (4, 84, 84), 18).to(memory_format=torch.channels_last)
    ctx = PreferenceContext(
        EnvSpec("x", (4, 84, 84), "uint8", 18), None, policy, torch.device("cpu"), 0.99
    )
    conserve = build_preference("conserve", {"threshold": 0.03, "eta": 0.01}, ctx)
    batch = types.SimpleNamespace(flat_obs=torch.randint(0, 255, (64, 4, 84, 84)).float())
    with torch.no_grad(), torch.autocast("cpu", dtype=torch.bfloat16):
        out = policy(batch.flat_obs)
        out.logits = out.logits.float()  # as Trainer.update does
        d = conserve.violation(batch, out)
    assert d.dtype == torch.float32
    assert torch.equal(d, torch.zeros_like(d))
