defaults:
  - _classic
  - _self_
name: pendulum
id: Pendulum-v1
torque_bins: 11  # Pendulum-v1 torque in [-2, 2] as 11 discrete actions
hparams:
  # Rewards reach -16.3 a step; unscaled, A2C with the paper's settings does not learn the
  # swing-up in the paper's budget (seed 0: -1399 after 800k steps). See paper/CHOICES.md.
  reward_scale: 0.1
