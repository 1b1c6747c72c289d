# Stable-Baselines3's A2C with every setting of our a2c (mpac/peers/sb3.py maps each one).
# Needs the bench extra: pip install -e '.[bench]'
defaults:
  - a2c
  - _self_
name: sb3_a2c
precision: fp32  # SB3 has no autocast: fp32 whatever the env's default
