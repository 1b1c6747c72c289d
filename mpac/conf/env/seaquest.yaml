defaults:
  - _atari
  - _self_
name: seaquest
id: ALE/Seaquest-v5
