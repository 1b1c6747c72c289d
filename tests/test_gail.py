"""The GAIL preference: reward, n-step advantage and gradient against hand computation, the
discriminator's power to separate expert from random transitions, and a pinned smoke-scale
Pendulum run of M-PAC with all four preferences.

Measured (seed 0, CPU, one thread): trained for 600 BCE steps on 40 expert vs 40 random
transitions a step (the batch of a Pendulum update), the discriminator separates held-out expert
and random-policy transitions (other recordings, seed 1) with an AUC of 0.894; 0.5 is chance, and
an oracle scoring each pair by the expert's own pi(a|s) gets 0.941 (both policies start from the
same states and the expert's preferred action has ~0.8 of its mass, so no score can be perfect).
The test asks for at least 0.85.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from mpac.config import compose_config
from mpac.demos import play_policy
from mpac.envs import EnvSpec, make_eval_env
from mpac.networks import ActorCritic
from mpac.preferences import PreferenceContext, build_preference
from mpac.preferences.gail import Discriminator, discriminator_loss, gail_reward, gail_violation
from mpac.rollout import Rollout
from tests.conftest import run_training
from tests.demo_fixtures import PENDULUM, fixed_policy, write_demos

SPEC = EnvSpec(PENDULUM["env_id"], tuple(PENDULUM["obs_shape"]), "float32", PENDULUM["n_actions"])
MIN_AUC = 0.85


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    return write_demos(tmp_path_factory.mktemp("demos"), 400)


def make_gail(demos, gamma: float = 0.9, **knobs):
    cfg = compose_config(["env=pendulum", "algo=mpac", "preferences=[gail]"])
    torch.manual_seed(0)
    policy = ActorCritic("mlp", SPEC.obs_shape, SPEC.n_actions)
    ctx = PreferenceContext(SPEC, cfg.env, policy, torch.device("cpu"), gamma, str(demos), 0)
    return build_preference("gail", {"threshold": 0.1, **knobs}, ctx)


def sigmoid(z: float) -> float:
    return 1.0 / (1.0 + math.exp(-z))


# -- reward ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "form, by_hand",
    [
        ("neg_log_one_minus_d", lambda z: -math.log(1.0 - sigmoid(z))),
        ("log_d", lambda z: math.log(sigmoid(z))),
        ("logit", lambda z: math.log(sigmoid(z)) - math.log(1.0 - sigmoid(z))),
    ],
)
def test_reward_forms_match_hand_computation(form, by_hand):
    logits = [-6.0, -1.5, 0.0, 0.7, 4.0]
    rewards = gail_reward(torch.tensor(logits, dtype=torch.float64), form)
    assert rewards.tolist() == pytest.approx([by_hand(z) for z in logits], rel=1e-12)


def test_default_reward_is_positive_and_grows_as_transitions_look_expert():
    rewards = gail_reward(torch.linspace(-10, 10, 21))
    assert (rewards > 0).all() and (rewards.diff() > 0).all()


def test_discriminator_loss_and_accuracy_by_hand():
    class Fixed(torch.nn.Module):
        def forward(self, obs, actions):
            return obs[:, 0]

    agent = (torch.tensor([[-1.0], [0.5]]), torch.zeros(2, dtype=torch.long))
    demo = (torch.tensor([[2.0], [-0.2]]), torch.zeros(2, dtype=torch.long))
    loss, accuracy = discriminator_loss(Fixed(), agent, demo)
    bce_agent = -(math.log(1 - sigmoid(-1.0)) + math.log(1 - sigmoid(0.5))) / 2
    bce_demo = -(math.log(sigmoid(2.0)) + math.log(sigmoid(-0.2))) / 2
    assert float(loss) == pytest.approx(bce_agent + bce_demo, rel=1e-6)
    assert accuracy == 0.5  # right on -1.0 (agent) and 2.0 (demo), wrong on the other two


# -- n-step A_gail and the gradient of d_gail ------------------------------------------------


def hand_rollout() -> tuple[Rollout, torch.Tensor]:
    """T=3 steps of N=2 envs: env 0 runs on; env 1 is cut by a time limit at t=0 and
    terminates at t=2."""
    torch.manual_seed(1)
    T, N = 3, 2
    obs = torch.randn(T, N, 3)
    actions = torch.tensor([[3, 7], [0, 10], [5, 5]])
    terminated = torch.tensor([[False, False], [False, False], [False, True]])
    truncated = torch.tensor([[False, True], [False, False], [False, False]])
    final_obs = torch.randn(T, N, 3)
    batch = Rollout(obs, actions, torch.zeros(T, N), terminated, truncated, final_obs,
                    torch.zeros(T, N), torch.randn(N, 3))  # fmt: skip
    rewards = torch.tensor([[0.5, 1.0], [0.25, 2.0], [1.5, 0.75]])
    return batch, rewards


def test_gail_returns_are_n_step_returns_bootstrapped_with_v_gail(demo_file):
    gail = make_gail(demo_file, gamma=0.9)
    with torch.no_grad():  # a constant V_gail = 2.0 makes the recursion easy to write out
        gail.value_head.weight.zero_()
        gail.value_head.bias.fill_(2.0)
    batch, r = hand_rollout()
    returns = gail.gail_returns(batch, r)
    g, v = 0.9, 2.0
    env0 = [r[0, 0] + g * (r[1, 0] + g * (r[2, 0] + g * v)), r[1, 0] + g * (r[2, 0] + g * v),
            r[2, 0] + g * v]  # fmt: skip
    env1 = [r[0, 1] + g * v, r[1, 1] + g * r[2, 1], r[2, 1]]  # cut at t=0; terminal at t=2
    expected = torch.tensor([[env0[t], env1[t]] for t in range(3)])
    assert torch.allclose(returns, expected, atol=1e-6)


@pytest.mark.parametrize("reading", ["signed", "positive"])
def test_violation_and_its_gradient_match_hand_computation(reading, demo_file):
    """d = -log pi(a|s) * A_gail and grad d = -A_gail * grad log pi, A_gail detached; under
    ``violation=positive`` with max(A_gail, 0) in place of A_gail."""
    gail = make_gail(demo_file, violation=reading)
    batch, _ = hand_rollout()
    gail.returns = torch.tensor([1.0, -2.0, 0.5, 3.0, -0.25, 0.0])
    out = gail.policy[0](batch.flat_obs)
    logits = out.logits.detach().requires_grad_(True)
    out.logits = logits
    d = gail.violation(batch, out)
    values = gail.value(out.features).detach()
    advantages = gail.returns - values
    assert (advantages < 0).any() and (advantages > 0).any()  # the readings differ here
    if reading == "positive":
        advantages = advantages.clamp(min=0)
        assert (d >= 0).all()
    log_pi = torch.log_softmax(logits.detach(), -1)
    a = batch.flat_actions
    assert torch.allclose(d, -log_pi[torch.arange(6), a] * advantages, atol=1e-6)
    d.mean().backward()
    # d/dlogits of log softmax at a is onehot(a) - softmax: the hand gradient of mean(d).
    onehot = torch.nn.functional.one_hot(a, SPEC.n_actions).float()
    by_hand = -(advantages[:, None] * (onehot - log_pi.exp())) / len(a)
    assert torch.allclose(logits.grad, by_hand, atol=1e-6)
    assert gail.value_head.weight.grad is None  # A_gail is a constant in d


def test_violation_readings_against_numbers_worked_by_hand():
    """pi(a|s) = 1/2, 1/4, 1/8 with A_gail = 2, -1, 0.5: d = ln 2 * 2, ln 4 * -1, ln 8 * 0.5
    signed; the negative term is 0 under positive. Their means against the threshold 0.1:
    signed ln 2 (2 - 2 + 1.5) / 3 = 0.347, positive ln 2 (2 + 1.5) / 3 = 0.809."""
    log_prob = torch.log(torch.tensor([0.5, 0.25, 0.125]))
    advantages = torch.tensor([2.0, -1.0, 0.5])
    ln2 = math.log(2)
    signed = gail_violation(log_prob, advantages, "signed")
    positive = gail_violation(log_prob, advantages, "positive")
    torch.testing.assert_close(signed, torch.tensor([2 * ln2, -2 * ln2, 1.5 * ln2]))
    torch.testing.assert_close(positive, torch.tensor([2 * ln2, 0.0, 1.5 * ln2]))
    assert math.isclose(float(signed.mean()), ln2 * 1.5 / 3, rel_tol=1e-6)
    assert math.isclose(float(positive.mean()), ln2 * 3.5 / 3, rel_tol=1e-6)
    # all advantages negative: signed d is negative (lambda falls), positive d is 0
    assert (gail_violation(log_prob, -advantages.abs(), "signed") < 0).all()
    assert not gail_violation(log_prob, -advantages.abs(), "positive").any()
    with pytest.raises(ValueError, match="unknown GAIL violation"):
        gail_violation(log_prob, advantages, "sometimes")


def test_prepare_trains_the_discriminator_and_rewards_with_the_trained_one(demo_file):
    gail = make_gail(demo_file)
    batch, _ = hand_rollout()
    agent = (batch.flat_obs, batch.flat_actions)
    before = gail.discriminator(*agent).detach()
    metrics = gail.prepare(batch)
    after = gail.discriminator(*agent).detach()
    assert not torch.equal(before, after) and after.mean() < before.mean()  # agent: label 0
    assert set(metrics) == {"disc_accuracy", "disc_loss", "reward"}
    rewards = gail_reward(after).view(3, 2)
    assert torch.allclose(gail.returns, gail.gail_returns(batch, rewards).flatten())
    assert metrics["reward"] == pytest.approx(float(rewards.mean()), rel=1e-6)
    # V_gail learns from the auxiliary loss: (R - V)^2, with gradient into V_gail's head.
    out = gail.policy[0](batch.flat_obs)
    loss = gail.auxiliary_loss(batch, out)
    expected = 0.5 * (gail.returns - gail.value(out.features)).pow(2).mean()
    assert torch.allclose(loss, expected)
    loss.backward()
    assert gail.value_head.weight.grad.abs().sum() > 0


# -- the discriminator separates expert from random transitions --------------------------------


def auc(positive: np.ndarray, negative: np.ndarray) -> float:
    """Area under the ROC curve: P(score of a positive > score of a negative), ties half."""
    diff = positive[:, None] - negative[None, :]
    return float((diff > 0).mean() + 0.5 * (diff == 0).mean())


def transitions(policy: ActorCritic, seed: int, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    env = make_eval_env(compose_config(["env=pendulum", "algo=a2c"]).env, 1)
    played = play_policy(policy, env, seed=seed, transitions=n, max_steps=1000)
    return torch.from_numpy(played["obs"]), torch.from_numpy(played["actions"])


def test_discriminator_separates_expert_from_random_transitions():
    expert = fixed_policy()
    random_policy = ActorCritic("mlp", SPEC.obs_shape, SPEC.n_actions)
    with torch.no_grad():  # zero logits: the uniform random policy
        random_policy.policy_head.weight.zero_()
        random_policy.policy_head.bias.zero_()
    train = {"expert": transitions(expert, 0, 400), "random": transitions(random_policy, 0, 400)}
    test = {"expert": transitions(expert, 1, 400), "random": transitions(random_policy, 1, 400)}
    torch.manual_seed(0)
    disc = Discriminator("mlp", SPEC.obs_shape, SPEC.n_actions)
    optimizer = torch.optim.Adam(disc.parameters(), lr=3e-4)
    generator = torch.Generator().manual_seed(0)
    for _ in range(600):
        pick = [torch.randint(400, (40,), generator=generator) for _ in range(2)]
        agent = tuple(x[pick[0]] for x in train["random"])
        demo = tuple(x[pick[1]] for x in train["expert"])
        loss, _ = discriminator_loss(disc, agent, demo)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        scores = {k: disc(*v).numpy() for k, v in test.items()}
    held_out_auc = auc(scores["expert"], scores["random"])
    assert held_out_auc >= MIN_AUC, held_out_auc


# -- a smoke-scale M-PAC run with all four preferences ------------------------------------------

# Deterministic on CPU: returns are sums of 200 rewards, lambdas ~1e-3-sized sums of SGD steps.
TOLERANCES = {"eval_return_mean": {"atol": 1e-3, "rtol": 1e-6}, "lambda": {"atol": 1e-9},
              "violation": {"rtol": 1e-5, "atol": 1e-7}, "disc_accuracy": {"atol": 1e-6},
              "bc_agreement": {"atol": 1e-6}}  # fmt: skip
PREFERENCES = ("entropy", "conserve", "reference", "gail")


@pytest.mark.pinned
def test_pendulum_mpac_with_all_four_preferences_is_pinned(tmp_path, pinned_curves):
    demos = write_demos(tmp_path, 1000)
    metrics = run_training(
        tmp_path / "run", "env=pendulum", "algo=mpac", f"preferences=[{','.join(PREFERENCES)}]",
        f"demos={demos}", "seed=0", "scale=smoke", "preferences.reference.bc_epochs=5",
    )  # fmt: skip
    for k in PREFERENCES:
        for column in ("lambda", "violation", "threshold"):
            assert f"{column}/{k}" in metrics.columns
    assert metrics["threshold/reference"].eq(0.1).all() and metrics["threshold/gail"].eq(0.1).all()
    assert (metrics["lambda/reference"].iloc[-1] > 0) and (metrics["lambda/gail"].iloc[-1] > 0)
    columns = ["eval_return_mean", "disc_accuracy/gail", "bc_agreement/reference"]
    columns += [f"{c}/{k}" for k in PREFERENCES for c in ("lambda", "violation")]
    curves = {c: metrics[c].fillna(-1.0).to_numpy() for c in columns}
    tolerances = {c: TOLERANCES[c.split("/")[0]] for c in columns}
    pinned_curves(curves, tolerances=tolerances)
