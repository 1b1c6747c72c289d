"""GAIL preference (Section 4.4): follow the advantage of an adversarially learned reward.

A discriminator D(s, a) learns to tell demonstrated transitions from the agent's (Ho & Ermon
2016); from it comes a reward ``r_gail(s, a)``, a value function ``V_gail(s)`` and the n-step
advantage ``A_gail(s, a) = R_gail - V_gail(s)``. The preference is

    d_gail(pi, s, a) = -log pi(a|s) * A_gail(s, a),   A_gail detached,

so that ``grad d_gail = -A_gail * grad log pi(a|s)``: its Lagrangian term is a policy gradient on
the GAIL reward, weighted by lambda_gail. Where the paper is silent (see paper/DEMONSTRATIONS.md):

- D(s, a) = sigmoid(f(s)[a]): a network of the domain's architecture (2x512 MLP, or the Nature
  CNN) on the observation, with one logit per discrete action, the taken action's selected;
- D is trained every update, before the policy, by one Adam step of binary cross-entropy on the
  rollout (label 0) against an equal number of demonstrated transitions (label 1);
- the reward is ``-log(1 - D(s, a))`` (= softplus of the logit; a knob), computed after that step;
- V_gail is a linear head on the critic's 512 features (the shared trunk's; with
  ``env.shared_trunk=false`` the value network's, where V is), trained by squared error to the
  n-step GAIL returns (``auxiliary_loss``), bootstrapped like the task's returns;
- ``violation: positive`` reads d with ``max(A_gail, 0)``, so that it cannot go negative
  (:func:`gail_violation`; paper/CHOICES.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from mpac.demos import DemoSampler, load_demos
from mpac.networks import FEATURES, PolicyOutput, make_trunk, orthogonal_init
from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext
from mpac.returns import nstep_returns
from mpac.rollout import Rollout
from mpac.seeding import RunSeeds

REWARDS = ("neg_log_one_minus_d", "log_d", "logit")
VIOLATIONS = ("signed", "positive")


def gail_violation(log_prob: torch.Tensor, advantages: torch.Tensor,
                   reading: str = "signed") -> torch.Tensor:  # fmt: skip
    """d_gail per transition, ``advantages`` detached (paper/CHOICES.md, "GAIL's violation").

    - ``signed``: ``-log pi(a|s) * A_gail``, as the paper writes it. Negative wherever the
      action did worse than V_gail expects, so its mean is often below the threshold and
      lambda_gail falls back to 0;
    - ``positive``: ``-log pi(a|s) * max(A_gail, 0)``: only transitions whose action the GAIL
      reward favours, weighted by how little the policy uses it. It cannot go negative, so
      lambda_gail climbs while the policy under-uses GAIL-advantageous actions.
    """
    if reading == "signed":
        return -log_prob * advantages
    if reading == "positive":
        return -log_prob * advantages.clamp(min=0)
    raise ValueError(f"unknown GAIL violation {reading!r}; known: {', '.join(VIOLATIONS)}")


def gail_reward(logits: torch.Tensor, form: str = "neg_log_one_minus_d") -> torch.Tensor:
    """r(s, a) from the discriminator's logit z, D = sigmoid(z) the probability of "expert".

    - ``neg_log_one_minus_d``: ``-log(1 - D) = softplus(z) > 0`` (GAIL's usual form in code);
    - ``log_d``: ``log D = -softplus(-z) < 0``;
    - ``logit``: ``log D - log(1 - D) = z`` (AIRL's form).
    """
    if form == "neg_log_one_minus_d":
        return F.softplus(logits)
    if form == "log_d":
        return -F.softplus(-logits)
    if form == "logit":
        return logits
    raise ValueError(f"unknown GAIL reward {form!r}; known: {', '.join(REWARDS)}")


class Discriminator(nn.Module):
    """D(s, a) as a logit: a trunk on s, one output per discrete action, the one taken selected."""

    def __init__(self, network: str, obs_shape: tuple[int, ...], n_actions: int):
        super().__init__()
        self.trunk = make_trunk(network, obs_shape)
        self.head = orthogonal_init(nn.Linear(FEATURES, n_actions), 1.0)

    def forward(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        logits = self.head(self.trunk(obs))
        return logits.gather(1, actions[:, None]).squeeze(1)


def discriminator_loss(
    disc: Discriminator,
    agent: tuple[torch.Tensor, torch.Tensor],
    demo: tuple[torch.Tensor, torch.Tensor],
) -> tuple[torch.Tensor, float]:
    """BCE of D on agent (label 0) vs demonstrated (label 1) pairs, and D's accuracy on them."""
    agent_logits = disc(*agent).float()
    demo_logits = disc(*demo).float()
    loss = F.binary_cross_entropy_with_logits(
        agent_logits, torch.zeros_like(agent_logits)
    ) + F.binary_cross_entropy_with_logits(demo_logits, torch.ones_like(demo_logits))
    with torch.no_grad():
        correct = (agent_logits < 0).float().sum() + (demo_logits > 0).float().sum()
        accuracy = float(correct / (len(agent_logits) + len(demo_logits)))
    return loss, accuracy


@dataclass
class GailConfig(PreferenceConfig):
    reward: str = "neg_log_one_minus_d"  # r = -log(1 - D(s, a)); or log_d, logit
    disc_lr: float = 3e-4  # Adam, the discriminator's own optimiser
    disc_steps: int = 1  # BCE steps per update
    demo_batch_size: int | None = None  # None = the rollout's n_steps * num_envs
    value_coef: float = 0.5  # weight of V_gail's squared error in the update
    violation: str = "signed"  # d = -log pi * A_gail; positive: -log pi * max(A_gail, 0)

    def check(self) -> None:
        super().check()
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)}, got {self.reward!r}")
        if not self.disc_lr > 0 or self.disc_steps <= 0:
            raise ValueError(f"disc_lr and disc_steps must be > 0, got {self.disc_lr}, "
                             f"{self.disc_steps}")  # fmt: skip
        if self.demo_batch_size is not None and self.demo_batch_size <= 0:
            raise ValueError(f"demo_batch_size must be > 0 or null, got {self.demo_batch_size}")
        if not self.value_coef >= 0:
            raise ValueError(f"value_coef must be >= 0, got {self.value_coef}")
        if self.violation not in VIOLATIONS:
            raise ValueError(f"violation must be one of {', '.join(VIOLATIONS)}, got "
                             f"{self.violation!r}")  # fmt: skip


class Gail(Preference):
    name = "gail"
    needs_demonstrations = True  # the workflow records an expert's for every run of it
    Config = GailConfig

    def __init__(self, cfg: GailConfig, ctx: PreferenceContext):
        super().__init__(cfg, ctx)
        demos = load_demos(ctx.demos, ctx.spec)  # ConfigError before anything is written
        self.sampler = DemoSampler(demos, ctx.device, RunSeeds(ctx.seed).one("gail.sampler"))
        self.policy = [ctx.policy]  # a list, so that the policy is not a submodule of this one
        self.gamma = ctx.gamma
        with torch.random.fork_rng(devices=[] if ctx.device.type == "cpu" else None):
            # D's init has its own stream and leaves the run's RNG stream as it was
            torch.manual_seed(RunSeeds(ctx.seed).one("gail.init"))
            self.discriminator = Discriminator(
                ctx.env_cfg.network, ctx.spec.obs_shape, ctx.spec.n_actions
            ).to(ctx.device)
            self.value_head = orthogonal_init(nn.Linear(FEATURES, 1), 1.0).to(ctx.device)
        # D has its own optimiser, stepped in prepare(); V_gail trains with the policy
        self.disc_optimizer = torch.optim.Adam(self.discriminator.parameters(), lr=cfg.disc_lr)
        self.returns: torch.Tensor | None = None  # R_gail of the current batch, (T * N,)

    def value(self, features: torch.Tensor) -> torch.Tensor:
        """V_gail(s) on the critic's features."""
        return self.value_head(features).squeeze(-1).float()

    def prepare(self, batch: Rollout) -> dict[str, float]:
        """Train D on this rollout vs demonstrations, then compute the batch's n-step R_gail."""
        agent = (batch.flat_obs, batch.flat_actions)
        size = self.cfg.demo_batch_size or len(batch.flat_actions)
        for _ in range(self.cfg.disc_steps):
            loss, accuracy = discriminator_loss(
                self.discriminator, agent, self.sampler.sample(size)
            )
            self.disc_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.disc_optimizer.step()
        self.disc_optimizer.zero_grad(set_to_none=True)
        with torch.no_grad():
            logits = self.discriminator(*agent).float()
            rewards = gail_reward(logits, self.cfg.reward).view_as(batch.rewards)
            self.returns = self.gail_returns(batch, rewards).flatten()
        return {"disc_accuracy": accuracy, "disc_loss": float(loss.detach()),
                "reward": float(rewards.mean())}  # fmt: skip

    @torch.no_grad()
    def gail_returns(self, batch: Rollout, rewards: torch.Tensor) -> torch.Tensor:
        """n-step returns of r_gail, bootstrapped with V_gail as the task's are with V."""
        critic = self.policy[0].value_features
        last_values = self.value(critic(batch.last_obs))
        final_values = torch.zeros_like(rewards)
        cut = batch.truncated & ~batch.terminated
        if cut.any():
            final_values[cut] = self.value(critic(batch.final_obs[cut]))
        return nstep_returns(rewards, batch.terminated, batch.truncated, final_values,
                             last_values, self.gamma)  # fmt: skip

    def advantages(self, out: PolicyOutput) -> torch.Tensor:
        """A_gail(s, a) = R_gail - V_gail(s), detached."""
        if self.returns is None:
            raise RuntimeError("gail: violation() before prepare() on this batch")
        return (self.returns - self.value(out.value_features)).detach()

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        log_prob = out.dist.log_prob(batch.flat_actions)
        return gail_violation(log_prob, self.advantages(out), self.cfg.violation)

    def auxiliary_loss(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        """V_gail's squared error to R_gail (it also shapes the shared features, as V's does)."""
        return self.cfg.value_coef * (self.returns - self.value(out.value_features)).pow(2).mean()

    def trained_with_policy(self) -> list[nn.Parameter]:
        return list(self.value_head.parameters())
