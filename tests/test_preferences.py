import math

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
