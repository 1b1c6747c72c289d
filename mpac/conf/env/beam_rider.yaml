defaults:
  - _atari
  - _self_
name: beam_rider
id: ALE/BeamRider-v5
