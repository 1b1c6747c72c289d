# Synchronous A2C with n-step returns. lr and entropy_coef default to the paper's per-domain values.
name: a2c
n_steps: 5
gamma: 0.99
lr: ${env.hparams.lr}
adam_eps: 1.0e-5
entropy_coef: ${env.hparams.entropy_coef}
value_coef: 0.5
max_grad_norm: 0.5
lambda_lr: 1.0e-4
lambda_init: 0.0
reward_scale: ${env.hparams.reward_scale}  # learn from reward * scale; returns reported unscaled
default_preferences: []
