env:
  name: ms_pacman
  id: ALE/MsPacman-v5
  kind: atari
  network: cnn
  num_envs: 16
  hparams:
    lr: 0.0007
    entropy_coef: 0.01
    entropy_threshold: 1.5
    reward_scale: 1.0
  budgets:
    paper:
      epochs: 100
      steps_per_epoch: 6250
      eval_episodes: 20
      eval_max_steps: 27000
    medium:
      epochs: 100
      steps_per_epoch: 625
      eval_episodes: 5
      eval_max_steps: 4500
    small:
      epochs: 6
      steps_per_epoch: 400
      eval_episodes: 3
      eval_max_steps: 4500
    smoke:
      epochs: 2
      steps_per_epoch: 10
      eval_episodes: 2
      eval_max_steps: 100
  torque_bins: null
  shared_trunk: true
  env_groups: 1
  precision: auto
algo:
  name: sb3_ppo
  n_steps: 128
  gamma: 0.99
  lr: 0.00025
  adam_eps: 1.0e-05
  entropy_coef: 0.01
  value_coef: 0.5
  max_grad_norm: 0.5
  lambda_lr: 0.0001
  lambda_init: 0.0
  reward_scale: 1.0
  default_preferences: []
  precision: fp32
  n_epochs: 4
  batch_size: 256
  gae_lambda: 0.95
  clip_range: 0.1
  lr_schedule: linear
  clip_range_schedule: linear
  normalize_advantage: true
preferences: {}
seed: 3
scale: medium
budget:
  epochs: 100
  steps_per_epoch: 625
  eval_episodes: 5
  eval_max_steps: 4500
run_dir: results/medium/runs/ms_pacman/sb3-ppo/seed3
device: auto
threads: 1
precision: fp32
eval:
  greedy: false
demos: null
progress: log
logger:
- csv
