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
  name: mpac
  n_steps: 5
  gamma: 0.99
  lr: 0.0007
  adam_eps: 1.0e-05
  entropy_coef: 0.01
  value_coef: 0.5
  max_grad_norm: 0.5
  lambda_lr: 0.0001
  lambda_init: 0.0
  reward_scale: 1.0
  default_preferences:
  - entropy
  - conserve
  precision: null
preferences:
  entropy:
    threshold: 1.5
  conserve:
    threshold: 0.03
    eta: 0.01
  reference:
    threshold: 0.1
    dropout: 0.2
    bc_epochs: 20
    bc_batch_size: 256
    bc_lr: 0.001
    demo_batch_size: null
    bc_coef: 1.0
  gail:
    threshold: 0.1
    reward: neg_log_one_minus_d
    disc_lr: 0.0003
    disc_steps: 1
    demo_batch_size: null
    value_coef: 0.5
    violation: signed
seed: 0
scale: medium
budget:
  epochs: 100
  steps_per_epoch: 625
  eval_episodes: 5
  eval_max_steps: 4500
run_dir: results/medium/runs/ms_pacman/mpac-all/seed0
device: auto
threads: 1
precision: auto
eval:
  greedy: false
demos: results/medium/demos/ms_pacman/demos.npz
progress: log
logger:
- csv
