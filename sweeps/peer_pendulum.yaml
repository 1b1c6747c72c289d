# The base learner against a peer: our A2C and Stable-Baselines3's A2C with identical settings
# (network, Adam, n-step returns, coefficients: mpac/peers/sb3.py), on Pendulum at the paper's
# budget. Our A2C is the very runs of Figs. 1a and 1b (same id, so they run once).
artefact: peer_pendulum
title: "Peer check: our A2C against Stable-Baselines3 A2C, Pendulum"
kind: curves
reproduce_at: paper
envs: [pendulum]
variants:
  - {id: a2c, label: "A2C (ours)", algo: a2c}
  - {id: sb3-a2c, label: "A2C (Stable-Baselines3)", algo: sb3_a2c}
seeds: {paper: 0-9, medium: 0-9, small: 0-9, smoke: 0-2}
