env:
  name: seaquest
  id: ALE/Seaquest-v5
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
seed: 4
scale: medium
budget:
  epochs: 100
  steps_per_epoch: 625
  eval_episodes: 5
  eval_max_steps: 4500
run_dir: results/medium/runs/seaquest/mpac/seed4
device: auto
threads: 1
precision: auto
eval:
  greedy: false
demos: null
progress: log
logger:
- csv
