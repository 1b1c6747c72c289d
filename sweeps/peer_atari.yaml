# The base learner against a peer on two ALE games where A2C learns by 1M agent steps
# (public A2C logs, 16 envs and n_steps 5, show Seaquest at about 700 and Ms. Pac-Man at about 900
# by 2M steps, against about 60 and 230 untrained; Pong and Breakout need 4-6M). At the medium
# budget, 5 seeds. Our A2C is the runs of Table 1 at medium (seeds 0-4 of the same cells), so
# `table1 --config scale=medium` reuses them; the peer adds 10 SB3 runs.
artefact: peer_atari
title: "Peer check: our A2C against Stable-Baselines3 A2C, ALE"
kind: curves
reproduce_at: medium
envs: [seaquest, ms_pacman]
variants:
  - {id: a2c, label: "A2C (ours)", algo: a2c}
  - {id: sb3-a2c, label: "A2C (Stable-Baselines3)", algo: sb3_a2c}
seeds: {paper: 0-4, medium: 0-4, small: 0-4, smoke: 0-1}
