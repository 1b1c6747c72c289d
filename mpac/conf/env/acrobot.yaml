defaults:
  - _classic
  - _self_
name: acrobot
id: Acrobot-v1
