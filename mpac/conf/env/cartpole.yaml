defaults:
  - _classic
  - _self_
name: cartpole
id: CartPole-v1
