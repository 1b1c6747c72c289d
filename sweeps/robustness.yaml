# The robustness study on Pendulum: the runs of our alternative readings of the paper,
# each a baseline variant of Figs. 1a, 1b and 2 with the reading's overrides. Which claims each
# reading re-evaluates, and which baseline groups its runs stand in for, is data in
# mpac/report/readings.py; the report's "Robustness" section and this target's table are made
# from it (mpac/report/robustness.py). Only the variants the re-evaluated claims read are run; a
# baseline group a reading does not change (A2C under a reading of M-PAC) is reused as it is.
# Seeds 0-4: the report prints each claim's baseline verdict on seeds 0-4 beside its verdict on
# 0-9, which shows where five seeds suffice. Cost: `python -m mpac.plan.cost --scale paper
# --artefact robustness`.
artefact: robustness
title: "Robustness: the claims under alternative readings of the paper (Pendulum)"
kind: robustness
reproduce_at: paper  # the baselines' budget (Figs. 1a, 1b, 2)
envs: [pendulum]
variants:
  # (a) separate actor and critic networks (as Stable-Baselines3 builds them), reward unscaled
  - id: a2c-split-unscaled
    label: "A2C, split networks, reward x1"
    algo: a2c
    overrides: &split_unscaled [env.shared_trunk=false, env.hparams.reward_scale=1]
  - id: mpac-all-split-unscaled
    label: "M-PAC (all four), split networks, reward x1"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: *split_unscaled
  - id: mpac-all-no-gail-split-unscaled
    label: "M-PAC without GAIL, split networks, reward x1"
    algo: mpac
    preferences: [entropy, conserve, reference]
    overrides: *split_unscaled
  - id: mpac-all-no-reference-split-unscaled
    label: "M-PAC without reference, split networks, reward x1"
    algo: mpac
    preferences: [entropy, conserve, gail]
    overrides: *split_unscaled
  - id: mpac-split-unscaled
    label: "M-PAC (entropy + conserve), split networks, reward x1"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: *split_unscaled
  - id: mpac-entropy-split-unscaled
    label: "M-PAC (entropy), split networks, reward x1"
    algo: mpac
    preferences: [entropy]
    overrides: *split_unscaled
  - id: mpac-conserve-split-unscaled
    label: "M-PAC (conserve), split networks, reward x1"
    algo: mpac
    preferences: [conserve]
    overrides: *split_unscaled
  # (b) conserve's eta 0.001 and 0.1 (ours: 0.01); the variants with conserve only
  - id: mpac-eta1e-3
    label: "M-PAC (entropy + conserve), eta 0.001"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [preferences.conserve.eta=0.001]
  - id: mpac-conserve-eta1e-3
    label: "M-PAC (conserve), eta 0.001"
    algo: mpac
    preferences: [conserve]
    overrides: [preferences.conserve.eta=0.001]
  - id: mpac-all-eta1e-3
    label: "M-PAC (all four), eta 0.001"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: [preferences.conserve.eta=0.001]
  - id: mpac-eta1e-1
    label: "M-PAC (entropy + conserve), eta 0.1"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [preferences.conserve.eta=0.1]
  - id: mpac-conserve-eta1e-1
    label: "M-PAC (conserve), eta 0.1"
    algo: mpac
    preferences: [conserve]
    overrides: [preferences.conserve.eta=0.1]
  - id: mpac-all-eta1e-1
    label: "M-PAC (all four), eta 0.1"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: [preferences.conserve.eta=0.1]
  # (c) M-PAC without A2C's entropy bonus: the entropy preference as its "replacement" (A2C keeps
  # its bonus: it is A2C's)
  - id: mpac-nobonus
    label: "M-PAC (entropy + conserve), no entropy bonus"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [algo.entropy_coef=0]
  - id: mpac-entropy-nobonus
    label: "M-PAC (entropy), no entropy bonus"
    algo: mpac
    preferences: [entropy]
    overrides: [algo.entropy_coef=0]
  - id: mpac-conserve-nobonus
    label: "M-PAC (conserve), no entropy bonus"
    algo: mpac
    preferences: [conserve]
    overrides: [algo.entropy_coef=0]
  - id: mpac-all-nobonus
    label: "M-PAC (all four), no entropy bonus"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: [algo.entropy_coef=0]
  # (d) GAIL's violation -log pi(a|s) * max(A_GAIL, 0), which cannot go negative; the variants
  # with GAIL only
  - id: mpac-all-gail-positive
    label: "M-PAC (all four), GAIL violation positive"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: [preferences.gail.violation=positive]
  - id: mpac-all-no-reference-gail-positive
    label: "M-PAC without reference, GAIL violation positive"
    algo: mpac
    preferences: [entropy, conserve, gail]
    overrides: [preferences.gail.violation=positive]
  # (e) the multipliers' learning rate x10 (the paper's: 1e-4), a sensitivity check
  - id: mpac-lambda-lr1e-3
    label: "M-PAC (entropy + conserve), lambda lr 1e-3"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [algo.lambda_lr=1e-3]
  - id: mpac-entropy-lambda-lr1e-3
    label: "M-PAC (entropy), lambda lr 1e-3"
    algo: mpac
    preferences: [entropy]
    overrides: [algo.lambda_lr=1e-3]
  - id: mpac-conserve-lambda-lr1e-3
    label: "M-PAC (conserve), lambda lr 1e-3"
    algo: mpac
    preferences: [conserve]
    overrides: [algo.lambda_lr=1e-3]
  - id: mpac-all-lambda-lr1e-3
    label: "M-PAC (all four), lambda lr 1e-3"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: [algo.lambda_lr=1e-3]
  # (f) 5 and 21 torque bins (ours: 11): the action space changes, so A2C too. No M-PAC with
  # demonstrations: they are recorded at 11 bins (one expert per env), and a run refuses them
  - id: a2c-bins5
    label: "A2C, 5 torque bins"
    algo: a2c
    overrides: [env.torque_bins=5]
  - id: mpac-bins5
    label: "M-PAC (entropy + conserve), 5 torque bins"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [env.torque_bins=5]
  - id: mpac-entropy-bins5
    label: "M-PAC (entropy), 5 torque bins"
    algo: mpac
    preferences: [entropy]
    overrides: [env.torque_bins=5]
  - id: mpac-conserve-bins5
    label: "M-PAC (conserve), 5 torque bins"
    algo: mpac
    preferences: [conserve]
    overrides: [env.torque_bins=5]
  - id: a2c-bins21
    label: "A2C, 21 torque bins"
    algo: a2c
    overrides: [env.torque_bins=21]
  - id: mpac-bins21
    label: "M-PAC (entropy + conserve), 21 torque bins"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: [env.torque_bins=21]
  - id: mpac-entropy-bins21
    label: "M-PAC (entropy), 21 torque bins"
    algo: mpac
    preferences: [entropy]
    overrides: [env.torque_bins=21]
  - id: mpac-conserve-bins21
    label: "M-PAC (conserve), 21 torque bins"
    algo: mpac
    preferences: [conserve]
    overrides: [env.torque_bins=21]
  # (h) PID multipliers (Stooke, Achiam and Abbeel 2020) in place of the paper's SGD, every M-PAC
  # arm of Figs. 1a, 1b and 2 (the gains: paper/CHOICES.md, "The PID multiplier update")
  - id: mpac-all-pid
    label: "M-PAC (all four), PID multipliers"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
    overrides: &pid [algo.multiplier=pid]
  - id: mpac-all-no-entropy-pid
    label: "M-PAC without entropy, PID multipliers"
    algo: mpac
    preferences: [conserve, reference, gail]
    overrides: *pid
  - id: mpac-all-no-conserve-pid
    label: "M-PAC without conserve, PID multipliers"
    algo: mpac
    preferences: [entropy, reference, gail]
    overrides: *pid
  - id: mpac-all-no-reference-pid
    label: "M-PAC without reference, PID multipliers"
    algo: mpac
    preferences: [entropy, conserve, gail]
    overrides: *pid
  - id: mpac-all-no-gail-pid
    label: "M-PAC without GAIL, PID multipliers"
    algo: mpac
    preferences: [entropy, conserve, reference]
    overrides: *pid
  - id: mpac-pid
    label: "M-PAC (entropy + conserve), PID multipliers"
    algo: mpac
    preferences: [entropy, conserve]
    overrides: *pid
  - id: mpac-entropy-pid
    label: "M-PAC (entropy), PID multipliers"
    algo: mpac
    preferences: [entropy]
    overrides: *pid
  - id: mpac-conserve-pid
    label: "M-PAC (conserve), PID multipliers"
    algo: mpac
    preferences: [conserve]
    overrides: *pid
# smoke: one seed, enough to check the plumbing (every cell is pending below 5 seeds anyway)
seeds: {paper: 0-4, medium: 0-4, small: 0-4, smoke: 0}
