# Fig. 1b on Acrobot: the appendix lists its classic-control hyper-parameters under an "Acrobot"
# heading, so the no-demonstration ablation may have been run there. Same variants and budgets as
# sweeps/fig1b.yaml.
artefact: fig1b_acrobot
title: "Fig. 1b on Acrobot: ablation, no demonstrations (the appendix's alternative reading)"
kind: curves
reproduce_at: paper  # the paper's own budget (800k steps) fits a laptop
envs: [acrobot]
variants:
  - {id: a2c, label: A2C, algo: a2c}
  - {id: mpac, label: "M-PAC (entropy + conserve)", algo: mpac, preferences: [entropy, conserve]}
  - {id: mpac-entropy, label: "M-PAC (entropy)", algo: mpac, preferences: [entropy]}
  - {id: mpac-conserve, label: "M-PAC (conserve)", algo: mpac, preferences: [conserve]}
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
