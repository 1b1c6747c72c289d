defaults:
  - _atari
  - _self_
name: space_invaders
id: ALE/SpaceInvaders-v5
