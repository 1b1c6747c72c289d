# Fig. 1a: Pendulum ablation with demonstrations. A2C; M-PAC with all four preferences;
# M-PAC without each one of the four. The demonstrations come from sweeps/demonstrations.yaml.
artefact: fig1a
title: "Fig. 1a: Pendulum ablation, with demonstrations"
kind: curves
reproduce_at: paper  # the paper's own budget (800k steps) fits a laptop
envs: [pendulum]
variants:
  - {id: a2c, label: A2C, algo: a2c}
  - id: mpac-all
    label: "M-PAC (all four)"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
  - id: mpac-all-no-entropy
    label: "M-PAC without entropy"
    algo: mpac
    preferences: [conserve, reference, gail]
  - id: mpac-all-no-conserve
    label: "M-PAC without conserve"
    algo: mpac
    preferences: [entropy, reference, gail]
  - id: mpac-all-no-reference
    label: "M-PAC without reference (BC)"
    algo: mpac
    preferences: [entropy, conserve, gail]
  - id: mpac-all-no-gail
    label: "M-PAC without GAIL"
    algo: mpac
    preferences: [entropy, conserve, reference]
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
# Budgets are the env's (mpac/conf/env/_classic.yaml): the paper's 100 x 1000 x 8 envs = 800k
# env steps, also at small scale.
