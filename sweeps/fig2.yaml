# Fig. 2: the multipliers lambda_k of M-PAC with all four preferences on Pendulum, against steps.
# The same cells as Fig. 1a's "mpac-all".
artefact: fig2
title: "Fig. 2: Multipliers over time, M-PAC (all four) on Pendulum"
kind: lambdas
reproduce_at: paper  # the paper's own budget (800k steps) fits a laptop
envs: [pendulum]
variants:
  - id: mpac-all
    label: "M-PAC (all four)"
    algo: mpac
    preferences: [entropy, conserve, reference, gail]
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
