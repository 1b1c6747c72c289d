# M-PAC on top of A2C. Without a preferences=[...] override it takes Table 1's entropy + conserve.
defaults:
  - a2c
  - _self_
name: mpac
default_preferences: [entropy, conserve]
lambda_lr: 1.0e-4  # plain SGD on the multipliers (paper appendix)
lambda_init: 0.0
