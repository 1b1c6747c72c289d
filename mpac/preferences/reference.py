"""Reference-policy preference (Section 4.3): stay close to a policy behaviour-cloned from demos.

``d = KL(pi_theta(.|s) || pi_ref(.|s))``, pi_ref learned by behaviour cloning (supervised
cross-entropy on the demonstrated actions). The appendix gives the architecture:

- classic control: "Training and Reference policy for Behavior Cloning are separate with identical
  architectures" (2x512 ReLU MLP) with dropout 0.2. pi_ref is trained on the demonstrations before
  the run, here in ``__init__``, then frozen;
- ALE: "Training and Behavior Cloned Reference policy share the features of this fully connected
  hidden layer. Behavior cloning additionally applies dropout of 20% on top of these features."
  pi_ref is a head on the policy's 512 features, trained during the run on one demonstration batch
  per update (``auxiliary_loss``); its cross-entropy also trains the shared features.

pi_ref is a fixed target inside d: no gradient reaches it (or the shared features) through d, and
it is evaluated without dropout.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from mpac.demos import Demos, DemoSampler, demo_tensors, load_demos
from mpac.networks import FEATURES, PolicyOutput, make_trunk, orthogonal_init
from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext
from mpac.preferences.conserve import categorical_kl
from mpac.rollout import Rollout
from mpac.seeding import RunSeeds


@dataclass
class ReferenceConfig(PreferenceConfig):
    dropout: float = 0.2  # paper appendix, both domains
    bc_epochs: int = 20  # classic control: passes over the demonstrations before the run
    bc_batch_size: int = 256  # classic control: minibatch of the supervised pre-training
    bc_lr: float = 1e-3  # classic control: Adam learning rate of the pre-training
    demo_batch_size: int | None = None  # ALE: demos per update; None = the rollout's T * N
    bc_coef: float = 1.0  # ALE: weight of the BC head's cross-entropy in the update

    def check(self) -> None:
        super().check()
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"dropout must be in [0, 1), got {self.dropout}")
        for key in ("bc_epochs", "bc_batch_size"):
            if getattr(self, key) <= 0:
                raise ValueError(f"{key} must be > 0, got {getattr(self, key)}")
        if not self.bc_lr > 0 or not self.bc_coef >= 0:
            raise ValueError(
                f"bc_lr must be > 0 and bc_coef >= 0, got {self.bc_lr}, {self.bc_coef}"
            )
        if self.demo_batch_size is not None and self.demo_batch_size <= 0:
            raise ValueError(f"demo_batch_size must be > 0 or null, got {self.demo_batch_size}")


class BCPolicy(nn.Module):
    """The separate reference network of classic control: the policy's trunk with dropout."""

    def __init__(self, network: str, obs_shape: tuple[int, ...], n_actions: int, dropout: float):
        super().__init__()
        self.trunk = make_trunk(network, obs_shape, dropout)
        self.head = orthogonal_init(nn.Linear(FEATURES, n_actions), 0.01)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.head(self.trunk(obs))


def behaviour_clone(
    model: nn.Module,
    obs: torch.Tensor,
    actions: torch.Tensor,
    *,
    epochs: int,
    batch_size: int,
    lr: float,
    seed: int,
) -> list[float]:
    """Fit ``model``'s logits to the demonstrated actions by cross-entropy; returns epoch losses.

    The model is left in eval mode (dropout off), as it is used from then on.
    """
    generator = torch.Generator().manual_seed(seed)
    optimizer = torch.optim.Adam(model.parameters(), lr=lr)
    model.train()
    losses = []
    for _ in range(epochs):
        order = torch.randperm(len(actions), generator=generator).to(obs.device)
        total = 0.0
        for start in range(0, len(actions), batch_size):
            idx = order[start : start + batch_size]
            loss = F.cross_entropy(model(obs[idx]), actions[idx])
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(actions))
    model.eval()
    return losses


class Reference(Preference):
    name = "reference"
    needs_demonstrations = True  # the workflow records an expert's for every run of it
    Config = ReferenceConfig

    def __init__(self, cfg: ReferenceConfig, ctx: PreferenceContext):
        super().__init__(cfg, ctx)
        demos = load_demos(ctx.demos, ctx.spec)  # ConfigError before anything is written
        self.shared = ctx.env_cfg.network == "cnn"
        self.policy = [ctx.policy]  # a list, so that the policy is not a submodule of this one
        self.last_bc_loss = float("nan")
        if self.shared:
            self.head = nn.Sequential(
                nn.Dropout(cfg.dropout),
                orthogonal_init(nn.Linear(FEATURES, ctx.spec.n_actions), 0.01),
            )
            seed = RunSeeds(ctx.seed).one("reference.sampler")
            self.sampler = DemoSampler(demos, ctx.device, seed)
        else:
            self.reference = self._pretrain(demos, ctx)
            self.reference.requires_grad_(False)

    def _pretrain(self, demos: Demos, ctx: PreferenceContext) -> BCPolicy:
        """Classic control: clone the demonstrations into a separate network before the run.

        Its own RNG streams (the run's ``reference.*`` seeds), so that the run's stream does not
        depend on whether this preference is used."""
        cfg = self.cfg
        with torch.random.fork_rng(devices=[] if ctx.device.type == "cpu" else None):
            torch.manual_seed(RunSeeds(ctx.seed).one("reference.init"))
            model = BCPolicy(ctx.env_cfg.network, ctx.spec.obs_shape, ctx.spec.n_actions,
                             cfg.dropout).to(ctx.device)  # fmt: skip
            obs, actions = demo_tensors(demos, ctx.device)
            self.bc_losses = behaviour_clone(
                model, obs, actions, epochs=cfg.bc_epochs, batch_size=cfg.bc_batch_size,
                lr=cfg.bc_lr, seed=RunSeeds(ctx.seed).one("reference.bc"),
            )  # fmt: skip
        with torch.no_grad():
            self.bc_agreement = float((model(obs).argmax(-1) == actions).float().mean())
        return model

    def train(self, mode: bool = True) -> Reference:
        """Keep the pre-trained classic pi_ref in eval mode (no dropout) whatever the mode."""
        super().train(mode)
        if not self.shared:
            self.reference.eval()
        return self

    def reference_logits(self, obs: torch.Tensor, features: torch.Tensor | None = None):
        """pi_ref's logits, without dropout and without gradient (a fixed target in d)."""
        with torch.no_grad():
            if not self.shared:
                return self.reference(obs)
            linear = self.head[1]
            return F.linear(features, linear.weight, linear.bias)

    def violation(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor:
        ref = self.reference_logits(batch.flat_obs, out.features.detach() if self.shared else None)
        return categorical_kl(out.logits, ref.float())

    def auxiliary_loss(self, batch: Rollout, out: PolicyOutput) -> torch.Tensor | None:
        """ALE: one step of behaviour cloning of the head (and shared features) per update."""
        if not self.shared:
            return None
        size = self.cfg.demo_batch_size or batch.num_steps * batch.num_envs
        obs, actions = self.sampler.sample(size)
        logits = self.head(self.policy[0].trunk(obs)).float()
        loss = F.cross_entropy(logits, actions)
        self.last_bc_loss = float(loss.detach())
        return self.cfg.bc_coef * loss

    def trained_with_policy(self) -> list[nn.Parameter]:
        """ALE: the BC head (the classic pi_ref is trained before the run, then fixed)."""
        return list(self.head.parameters()) if self.shared else []

    def prepare(self, batch: Rollout) -> dict[str, float]:
        """Logs how well pi_ref fits the demonstrations: classic, agreement of its argmax with the
        demonstrated actions after pre-training; ALE, the BC cross-entropy of the update before
        (NaN at the first)."""
        if self.shared:
            return {"bc_loss": self.last_bc_loss}
        return {"bc_agreement": self.bc_agreement}


__all__ = ["BCPolicy", "Reference", "ReferenceConfig", "behaviour_clone"]
