"""The figures of paper/DEMONSTRATIONS.md, measured on a trained expert's directory.

    python paper/measure_demonstrations.py runs/expert/pendulum/seed0

The directory holds ``policy.pt`` (``python -m mpac.expert``), ``demos.npz`` (10,000 transitions,
seed 0) and ``demos_heldout.npz`` (2,000 transitions, seed 1), both from ``python -m mpac.demos``.
Prints JSON: the expert over 50 fresh episodes (sampled and greedy); the reference preference's
behaviour cloning (its defaults) against the expert on the held-out states; a discriminator's
held-out AUC on expert vs uniform-random transitions. CPU, one thread, fixed seeds.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import torch

from mpac.config import compose_config
from mpac.demos import load_demos, load_policy, play_policy
from mpac.envs import make_eval_env
from mpac.evaluate import evaluate
from mpac.networks import ActorCritic
from mpac.preferences import PreferenceContext, build_preference
from mpac.preferences.gail import Discriminator, discriminator_loss

DISC_STEPS = 2000
BATCH = 40  # a Pendulum update's 5 steps x 8 envs


def auc(positive: np.ndarray, negative: np.ndarray) -> float:
    diff = positive[:, None] - negative[None, :]
    return float((diff > 0).mean() + 0.5 * (diff == 0).mean())


def main(run_dir: str) -> dict:
    torch.set_num_threads(1)
    cpu = torch.device("cpu")
    expert, _ = load_policy(f"{run_dir}/policy.pt")
    env_cfg = compose_config(["env=pendulum", "algo=mpac", "preferences=[reference]"]).env
    out: dict = {}
    for greedy in (False, True):
        result = evaluate(expert, make_eval_env(env_cfg, 50), cpu, 1000, greedy=greedy,
                          seeds=[100 + i for i in range(50)],
                          generator=torch.Generator().manual_seed(0))  # fmt: skip
        out["greedy" if greedy else "sampled"] = {"mean": result.mean, "std": result.std}
    demos, held = load_demos(f"{run_dir}/demos.npz"), load_demos(f"{run_dir}/demos_heldout.npz")
    out["demo_episode_return_mean"] = float(np.mean(demos.meta["episode_returns"]))

    torch.manual_seed(0)
    ctx = PreferenceContext(
        make_eval_env(env_cfg, 1).spec,
        env_cfg,
        ActorCritic("mlp", (3,), 11),
        cpu,
        0.99,
        f"{run_dir}/demos.npz",
        0,
    )
    reference = build_preference("reference", {"threshold": 0.1}, ctx)  # fmt: skip
    obs, actions = torch.from_numpy(held.obs), torch.from_numpy(held.actions)
    with torch.no_grad():
        expert_logits = expert.logits(obs)
    ref_logits = reference.reference_logits(obs)
    expert_choice, bc_choice = expert_logits.argmax(-1), ref_logits.argmax(-1)
    pi, pi_ref = (torch.distributions.Categorical(logits=x) for x in (expert_logits, ref_logits))
    out["bc"] = {
        "agrees_with_expert_argmax": float((bc_choice == expert_choice).float().mean()),
        "agrees_with_sampled_actions": float((bc_choice == actions).float().mean()),
        "chance": 1 / 11,
        "majority_of_expert_argmax": float(np.bincount(expert_choice.numpy()).max() / len(obs)),
        "expert_argmax_agrees_with_its_samples": float((expert_choice == actions).float().mean()),
        "expert_mean_max_prob": float(expert_logits.softmax(-1).max(-1).values.mean()),
        "kl_expert_to_bc": float(torch.distributions.kl_divergence(pi, pi_ref).mean()),
        "train_fit": reference.bc_agreement,
    }

    uniform = ActorCritic("mlp", (3,), 11)
    with torch.no_grad():
        uniform.policy_head.weight.zero_()
        uniform.policy_head.bias.zero_()

    def random_transitions(seed: int, n: int) -> tuple[torch.Tensor, torch.Tensor]:
        played = play_policy(uniform, make_eval_env(env_cfg, 1), seed=seed, transitions=n,
                             max_steps=1000)  # fmt: skip
        return torch.from_numpy(played["obs"]), torch.from_numpy(played["actions"])

    train_e = (torch.from_numpy(demos.obs), torch.from_numpy(demos.actions))
    train_r, test_r = random_transitions(0, len(demos)), random_transitions(1, len(held))
    torch.manual_seed(0)
    disc = Discriminator("mlp", (3,), 11)
    optimizer = torch.optim.Adam(disc.parameters(), lr=3e-4)
    generator = torch.Generator().manual_seed(0)
    for _ in range(DISC_STEPS):
        a, b = (torch.randint(len(demos), (BATCH,), generator=generator) for _ in range(2))
        loss, _ = discriminator_loss(disc, (train_r[0][a], train_r[1][a]),
                                     (train_e[0][b], train_e[1][b]))  # fmt: skip
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        out["disc_auc_held_out"] = auc(disc(obs, actions).numpy(), disc(*test_r).numpy())
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1]), indent=1))
