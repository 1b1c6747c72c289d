defaults:
  - _atari
  - _self_
name: ms_pacman
id: ALE/MsPacman-v5
