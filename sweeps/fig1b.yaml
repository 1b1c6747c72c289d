# Fig. 1b: Pendulum without demonstrations. A2C; M-PAC entropy + conserve; entropy only;
# conserve only. A2C is the same cell as in Fig. 1a.
artefact: fig1b
title: "Fig. 1b: Pendulum ablation, no demonstrations"
kind: curves
reproduce_at: paper  # the paper's own budget (800k steps) fits a laptop
envs: [pendulum]
variants:
  - {id: a2c, label: A2C, algo: a2c}
  - {id: mpac, label: "M-PAC (entropy + conserve)", algo: mpac, preferences: [entropy, conserve]}
  - {id: mpac-entropy, label: "M-PAC (entropy)", algo: mpac, preferences: [entropy]}
  - {id: mpac-conserve, label: "M-PAC (conserve)", algo: mpac, preferences: [conserve]}
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
