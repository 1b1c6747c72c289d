env:
  name: pendulum
  id: Pendulum-v1
  kind: classic
  network: mlp
  num_envs: 8
  hparams:
    lr: 0.0001
    entropy_coef: 0.1
    entropy_threshold: 2.0
    reward_scale: 0.1
  budgets:
    paper:
      epochs: 100
      steps_per_epoch: 1000
      eval_episodes: 10
      eval_max_steps: 1000
    medium:
      epochs: 100
      steps_per_epoch: 1000
      eval_episodes: 10
      eval_max_steps: 1000
    small:
      epochs: 100
      steps_per_epoch: 1000
      eval_episodes: 10
      eval_max_steps: 1000
    smoke:
      epochs: 2
      steps_per_epoch: 100
      eval_episodes: 3
      eval_max_steps: 500
  torque_bins: 11
  shared_trunk: true
  env_groups: 1
  precision: fp32
algo:
  name: mpac
  n_steps: 5
  gamma: 0.99
  lr: 0.0001
  adam_eps: 1.0e-05
  entropy_coef: 0.1
  value_coef: 0.5
  max_grad_norm: 0.5
  lambda_lr: 0.0001
  lambda_init: 0.0
  reward_scale: 0.1
  default_preferences:
  - entropy
  - conserve
  precision: null
  multiplier: pid
  pid:
    kp: 0.0
    ki: 0.0
    kd: 0.0
    ema: 0.99
    setpoint: 0.9
preferences:
  gail:
    threshold: 0.1
    reward: neg_log_one_minus_d
    disc_lr: 0.0003
    disc_steps: 1
    demo_batch_size: null
    value_coef: 0.5
    violation: signed
seed: 1
scale: paper
budget:
  epochs: 100
  steps_per_epoch: 1000
  eval_episodes: 10
  eval_max_steps: 1000
run_dir: results/paper/runs/pendulum/mpac-gail-lam0/seed1
device: auto
threads: 1
precision: fp32
eval:
  greedy: false
demos: results/paper/demos/pendulum/demos.npz
progress: log
logger:
- csv
