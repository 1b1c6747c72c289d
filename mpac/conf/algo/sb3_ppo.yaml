# Stable-Baselines3's PPO with rl-baselines3-zoo's Atari hyperparameters (hyperparams/ppo.yml,
# key atari); mpac/peers/sb3_ppo.py maps each setting, paper/CHOICES.md says where ours differ.
# The zoo's n_envs is 8; ours stays env.num_envs (16 on ALE), so that a scale's budget and
# evaluation points are those of every other run: env.num_envs=8 gives the zoo's rollout shape.
name: sb3_ppo
n_steps: 128  # per env, per rollout
n_epochs: 4
batch_size: 256
gamma: 0.99  # SB3's default
gae_lambda: 0.95  # SB3's default
lr: 2.5e-4
lr_schedule: linear  # the zoo's lin_2.5e-4: to 0 at the end of the budget
clip_range: 0.1
clip_range_schedule: linear  # the zoo's lin_0.1
normalize_advantage: true  # SB3's default
adam_eps: 1.0e-5  # SB3's default for Adam
entropy_coef: 0.01
value_coef: 0.5
max_grad_norm: 0.5  # SB3's default
reward_scale: ${env.hparams.reward_scale}  # learn from reward * scale; returns reported unscaled
default_preferences: []
precision: fp32  # SB3 has no autocast: fp32 whatever the env's default
