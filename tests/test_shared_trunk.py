"""``env.shared_trunk=false``: separate actor and critic networks of the same architecture (as
Stable-Baselines3 builds them), for our trainer, its preferences and the SB3 peer."""

from pathlib import Path

import pytest
import torch

from mpac.config import compose_config
from mpac.demos import load_policy
from mpac.envs import make_train_env
from mpac.networks import ActorCritic
from tests.conftest import run_training
from tests.demo_fixtures import write_demos


@pytest.mark.parametrize("network, obs_shape", [("mlp", (3,)), ("cnn", (4, 84, 84))])
def test_separate_trunks_keep_the_value_loss_off_the_actor(network, obs_shape):
    torch.manual_seed(0)
    shared = ActorCritic(network, obs_shape, 5)
    torch.manual_seed(0)
    separate = ActorCritic(network, obs_shape, 5, shared=False)
    # the shared network is the one of before; the separate one adds a critic trunk, made last
    assert shared.value_trunk is None and set(shared.state_dict()) < set(separate.state_dict())
    for name, tensor in shared.state_dict().items():
        assert torch.equal(tensor, separate.state_dict()[name]), name
    n_trunk = sum(p.numel() for p in separate.trunk.parameters())
    assert sum(p.numel() for p in separate.value_trunk.parameters()) == n_trunk
    obs = torch.rand(2, *obs_shape) * (255 if network == "cnn" else 1)
    out = separate(obs)
    torch.testing.assert_close(out.value_features, separate.value_features(obs))
    out.value.sum().backward()
    assert all(p.grad is None for p in separate.trunk.parameters())  # V moves its own trunk only
    assert all(p.grad is not None for p in separate.value_trunk.parameters())
    out = shared(obs)
    assert out.value_features is out.features


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    return write_demos(tmp_path_factory.mktemp("demos"), 400)


def test_all_four_preferences_run_with_separate_trunks(demo_file, tmp_path):
    """reference (a separate BC net on classic control) and gail (V_gail on the critic's
    features) work with two trunks; policy.pt says so and loads back."""
    args = [
        "env=pendulum",
        "algo=mpac",
        "preferences=[entropy,conserve,reference,gail]",
        "env.shared_trunk=false",
        "scale=smoke",
        "budget.epochs=1",
        f"demos={demo_file}",
    ]
    rows = run_training(tmp_path / "run", *args)
    assert list(rows.epoch) == [0, 1] and rows["violation/gail"].notna().iloc[-1]
    policy, meta = load_policy(tmp_path / "run" / "policy.pt")
    assert meta["shared_trunk"] is False and policy.value_trunk is not None


def test_ale_reference_head_sits_on_the_actor_trunk(tmp_path):
    from mpac.trainer import Trainer

    cfg = compose_config(
        [
            "env=pong",
            "algo=mpac",
            "preferences=[entropy]",
            "env.num_envs=2",
            "env.shared_trunk=false",
            "scale=smoke",
            f"run_dir={tmp_path}",
        ]
    )
    trainer = Trainer(cfg)
    ids = {id(p) for p in trainer.params}
    assert {id(p) for p in trainer.policy.value_trunk.parameters()} <= ids  # trained too


def test_the_sb3_peer_maps_it_to_share_features_extractor(tmp_path):
    pytest.importorskip("stable_baselines3")
    from mpac.peers import sb3

    cfg = compose_config(["env=pendulum", "algo=sb3_a2c", "env.shared_trunk=false",
                          f"run_dir={tmp_path / 'run'}"])  # fmt: skip
    env = make_train_env(cfg.env, num_threads=1)
    policy = sb3.make_sb3_a2c(cfg, env).policy
    assert not policy.share_features_extractor
    assert policy.pi_features_extractor is not policy.vf_features_extractor
    ours = sb3.to_actor_critic(policy, "mlp", env.spec.obs_shape, env.spec.n_actions)
    assert sum(p.numel() for p in ours.parameters()) == sum(p.numel() for p in policy.parameters())
    obs = torch.randn(4, *env.spec.obs_shape)
    with torch.no_grad():
        torch.testing.assert_close(sb3.EvalPolicy(policy).logits(obs), ours.logits(obs))
        torch.testing.assert_close(policy.predict_values(obs).squeeze(-1), ours(obs).value)


def test_a_peer_run_with_separate_trunks_writes_a_loadable_policy(tmp_path):
    pytest.importorskip("stable_baselines3")
    args = [
        "env=pendulum",
        "algo=sb3_a2c",
        "env.shared_trunk=false",
        "scale=smoke",
        "budget.epochs=1",
    ]
    run_training(tmp_path / "run", *args)
    policy, meta = load_policy(Path(tmp_path / "run" / "policy.pt"))
    assert meta["shared_trunk"] is False and policy.value_trunk is not None
