# Classic control: the paper's appendix ("Acrobot" section; used for Pendulum).
kind: classic
network: mlp
shared_trunk: true  # actor and critic on one trunk; false: two trunks, as SB3 builds them
num_envs: 8
precision: fp32  # the MLPs train in fp32 (bf16 autocast does not pay on them)
hparams:
  lr: 1.0e-4
  entropy_coef: 0.1
  entropy_threshold: 2.0
  reward_scale: 1.0  # the agent learns from reward * reward_scale (not in the paper)
budgets:
  paper: {epochs: 100, steps_per_epoch: 1000, eval_episodes: 10, eval_max_steps: 1000}
  medium: {epochs: 100, steps_per_epoch: 1000, eval_episodes: 10, eval_max_steps: 1000}  # = paper
  small: {epochs: 100, steps_per_epoch: 1000, eval_episodes: 10, eval_max_steps: 1000}
  smoke: {epochs: 2, steps_per_epoch: 100, eval_episodes: 3, eval_max_steps: 500}
