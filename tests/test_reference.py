"""The reference preference: behaviour cloning as the paper's appendix builds it, and its KL.

Measured (seed 0, CPU, one thread): cloned from 1,600 transitions of the fixed expert, pi_ref's
argmax is the expert's preferred action on 90.2% of held-out states (another recording's 400
states, seed 1), against 9.1% for chance (1/11) and 30.8% for always naming the expert's most
frequent action; the test asks for at least 80%. (It matches the expert's *sampled* actions less
often, 73%, since the expert puts ~0.2 of its mass elsewhere.)
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mpac.config import compose_config
from mpac.demos import load_demos, make_demos, save_demos
from mpac.envs import EnvSpec
from mpac.errors import ConfigError
from mpac.networks import ActorCritic
from mpac.preferences import PreferenceContext, build_preference
from mpac.preferences.reference import Reference, behaviour_clone
from mpac.rollout import Rollout
from mpac.trainer import Trainer
from tests.demo_fixtures import PENDULUM, fixed_policy, write_demos

SPEC = EnvSpec(PENDULUM["env_id"], tuple(PENDULUM["obs_shape"]), "float32", PENDULUM["n_actions"])
PACMAN = EnvSpec("ALE/MsPacman-v5", (4, 84, 84), "uint8", 9)
MIN_AGREEMENT = 0.8


@pytest.fixture(scope="module")
def demo_files(tmp_path_factory):
    """Training demos (8 episodes, seed 0) and held-out demos (2 episodes, seed 1)."""
    root = tmp_path_factory.mktemp("demos")
    train = write_demos(root, 1600, seed=0, name="train.npz")
    held_out = write_demos(root, 400, seed=1, name="held_out.npz")
    return train, held_out


def pendulum_context(demos, seed: int = 0) -> PreferenceContext:
    cfg = compose_config(["env=pendulum", "algo=mpac", "preferences=[reference]"])
    torch.manual_seed(seed)
    policy = ActorCritic("mlp", SPEC.obs_shape, SPEC.n_actions)
    return PreferenceContext(SPEC, cfg.env, policy, torch.device("cpu"), 0.99, str(demos), seed)


def make_reference(demos, **knobs) -> Reference:
    cfg = {"threshold": 0.1, **knobs}
    return build_preference("reference", cfg, pendulum_context(demos))


def rollout_of(obs: torch.Tensor, actions: torch.Tensor) -> Rollout:
    """A one-env rollout holding given states (only obs and actions matter to these tests)."""
    T = len(actions)
    obs, actions = obs.reshape(T, 1, *obs.shape[1:]), actions.reshape(T, 1)
    zeros, flags = torch.zeros(T, 1), torch.zeros(T, 1, dtype=torch.bool)
    return Rollout(obs, actions, zeros, flags, flags, torch.zeros_like(obs), zeros, obs[-1])


def test_bc_agrees_with_the_expert_on_held_out_states(demo_files):
    train, held_out = demo_files
    reference = make_reference(train)  # clones the training demos in __init__
    test = load_demos(held_out, SPEC)
    obs = torch.from_numpy(test.obs)
    with torch.no_grad():
        expert_choice = fixed_policy().logits(obs).argmax(-1)
    cloned_choice = reference.reference_logits(obs).argmax(-1)
    agreement = float((cloned_choice == expert_choice).float().mean())
    chance = 1 / SPEC.n_actions
    majority = np.bincount(expert_choice.numpy()).max() / len(expert_choice)
    assert agreement >= MIN_AGREEMENT, (agreement, chance, majority)
    assert agreement > majority + 0.4 and agreement > 8 * chance
    # The fit to the training demos' sampled actions, which the expert sometimes departs from.
    assert reference.bc_agreement > 0.7 and reference.bc_losses[-1] < reference.bc_losses[0]


def test_reference_network_is_the_papers_and_frozen(demo_files):
    reference = make_reference(demo_files[0], bc_epochs=1)
    dropouts = [m.p for m in reference.reference.modules() if isinstance(m, torch.nn.Dropout)]
    widths = [m.out_features for m in reference.reference.trunk.modules()
              if isinstance(m, torch.nn.Linear)]  # fmt: skip
    assert dropouts == [0.2, 0.2] and widths == [512, 512]
    assert not any(p.requires_grad for p in reference.parameters())  # joins no optimiser
    obs = torch.randn(64, 3)
    # Evaluated without dropout, even if the module is put in training mode.
    reference.train()
    assert not reference.reference.training
    assert torch.equal(reference.reference_logits(obs), reference.reference_logits(obs))


def test_violation_is_kl_to_the_reference_and_moves_only_the_policy(demo_files):
    reference = make_reference(demo_files[0], bc_epochs=1)
    policy = reference.policy[0]
    obs, actions = torch.randn(10, 3), torch.randint(11, (10,))
    out = policy(obs)
    d = reference.violation(rollout_of(obs, actions), out)
    pi = torch.distributions.Categorical(logits=out.logits)
    pi_ref = torch.distributions.Categorical(logits=reference.reference_logits(obs))
    assert torch.allclose(d, torch.distributions.kl_divergence(pi, pi_ref), atol=1e-6)
    assert (d >= 0).all()
    d.mean().backward()
    assert policy.policy_head.weight.grad.abs().sum() > 0


def test_behaviour_clone_fits_a_deterministic_rule():
    """The supervised step on its own: a rule of the state's sign is learnt almost exactly."""
    generator = torch.Generator().manual_seed(0)
    obs = torch.randn(512, 3, generator=generator)
    actions = (obs[:, 0] > 0).long() * 3 + (obs[:, 1] > 0).long()
    torch.manual_seed(0)
    from mpac.preferences.reference import BCPolicy

    model = BCPolicy("mlp", (3,), 11, dropout=0.2)
    losses = behaviour_clone(model, obs, actions, epochs=30, batch_size=64, lr=1e-3, seed=0)
    accuracy = float((model(obs).argmax(-1) == actions).float().mean())
    assert accuracy > 0.95 and losses[-1] < 0.3 * losses[0] and not model.training


def test_bad_knobs_are_refused_before_a_run():
    with pytest.raises(ConfigError, match="dropout must be in"):
        compose_config(
            ["env=pendulum", "preferences=[reference]", "preferences.reference.dropout=1"]
        )


# -- ALE: a BC head on the shared features, trained during the run --------------------------


@pytest.fixture(scope="module")
def pacman_demos(tmp_path_factory):
    """32 transitions of Ms. Pac-Man's shape (their content does not matter to these tests)."""
    rng = np.random.default_rng(0)
    demos = make_demos(
        rng.integers(0, 256, (32, *PACMAN.obs_shape), dtype=np.uint8),
        rng.integers(0, PACMAN.n_actions, 32), np.zeros(32), np.zeros(32, bool),
        np.zeros(32, bool), env="ms_pacman", spec=PACMAN, source={"kind": "test"}, seed=0,
    )  # fmt: skip
    path = tmp_path_factory.mktemp("pacman") / "demos.npz"
    save_demos(demos, path)
    return path


def test_ale_head_shares_the_features_and_learns_from_demos_during_the_run(pacman_demos, tmp_path):
    cfg = compose_config(["env=ms_pacman", "algo=mpac", "preferences=[reference,gail]",
                          f"demos={pacman_demos}", "scale=smoke", "env.num_envs=2",
                          f"run_dir={tmp_path / 'run'}", "device=cpu"])  # fmt: skip
    trainer = Trainer(cfg)
    reference = trainer.preferences["reference"]
    assert reference.shared and not hasattr(reference, "reference")
    assert [m.p for m in reference.head.modules() if isinstance(m, torch.nn.Dropout)] == [0.2]
    head_params = {id(p) for p in reference.head.parameters()}
    assert head_params <= {id(p) for p in trainer.params}  # joins the policy's Adam
    before = [p.detach().clone() for p in reference.head.parameters()]
    trunk_before = trainer.policy.trunk.net[0].weight.detach().clone()
    from mpac.trainer import EpochStats

    stats = EpochStats()
    for _ in range(2):  # prepare() logs the BC loss of the update before
        trainer.update(trainer.collect(stats), stats)
    after = list(reference.head.parameters())
    assert any(not torch.equal(a, p) for a, p in zip(before, after, strict=True))
    assert not torch.equal(trunk_before, trainer.policy.trunk.net[0].weight)
    assert np.isfinite(stats.extra["bc_loss/reference"])
    assert 0.0 <= stats.extra["disc_accuracy/gail"] <= 1.0
    # d's target is the head without dropout, and d sends no gradient into it.
    batch = trainer.collect(EpochStats())
    out = trainer.policy(batch.flat_obs)
    d = reference.violation(batch, out)
    assert torch.equal(d, reference.violation(batch, out))
    trainer.optimizer.zero_grad(set_to_none=True)
    d.mean().backward()
    assert all(p.grad is None for p in reference.head.parameters())
    assert trainer.policy.policy_head.weight.grad is not None
