defaults:
  - _classic
  - _self_
name: pendulum
id: Pendulum-v1
torque_bins: 11  # Pendulum-v1 torque in [-2, 2] as 11 discrete actions
