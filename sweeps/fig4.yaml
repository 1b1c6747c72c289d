# Fig. 4 (appendix): learning curves on the seven ALE games, M-PAC (entropy + conserve) vs A2C.
# The same cells as Table 1 (same ids, same budget): nothing is trained twice.
artefact: fig4
title: "Fig. 4: ALE learning curves, M-PAC (entropy + conserve) vs A2C"
kind: curves
reproduce_at: small  # 140 runs x 10M steps do not fit a laptop; see docs/WORKFLOW.md
envs: [beam_rider, space_invaders, ms_pacman, seaquest, qbert, pong, breakout]
variants:
  - {id: mpac, label: M-PAC, algo: mpac, preferences: [entropy, conserve]}
  - {id: a2c, label: A2C, algo: a2c}
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
