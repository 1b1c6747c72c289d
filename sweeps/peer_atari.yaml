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
seeds: {paper: 0-4, small: 0-4, smoke: 0-1}
budgets:
  paper: {epochs: 100, steps_per_epoch: 6250, eval_episodes: 20, eval_max_steps: 27000}
  small: {epochs: 6, steps_per_epoch: 400, eval_episodes: 3, eval_max_steps: 4500}
  smoke: {epochs: 2, steps_per_epoch: 10, eval_episodes: 2, eval_max_steps: 100}
