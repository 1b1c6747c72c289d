"""Other libraries' algorithms run through our workflow, with our envs, budgets and evaluation.

``python -m mpac.train algo=sb3_a2c ...`` (:mod:`mpac.peers.sb3`) trains Stable-Baselines3's A2C
with every setting of our ``algo=a2c`` and writes the same run files, so the two can be set side
by side in a sweep; ``algo=sb3_ppo`` (:mod:`mpac.peers.sb3_ppo`) trains its PPO with
rl-baselines3-zoo's Atari settings, likewise. A peer is a :class:`mpac.learner.Learner`,
trained, checkpointed and published by the same driver as ours (:func:`mpac.run.run`). A peer's
library is an optional dependency; :mod:`mpac.train` imports a peer only when asked for it, and
says how to install its library where it is missing.
"""
