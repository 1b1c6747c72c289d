# The base learner against a peer on two ALE games at the small budget, 5 seeds. Our A2C is the
# runs of Table 1 (seeds 0-4 of the same cells).
artefact: peer_atari
title: "Peer check: our A2C against Stable-Baselines3 A2C, ALE"
kind: curves
reproduce_at: small
envs: [pong, breakout]
variants:
  - {id: a2c, label: "A2C (ours)", algo: a2c}
  - {id: sb3-a2c, label: "A2C (Stable-Baselines3)", algo: sb3_a2c}
seeds: {paper: 0-4, medium: 0-4, small: 0-4, smoke: 0-1}
