defaults:
  - _atari
  - _self_
name: qbert
id: ALE/Qbert-v5
