"""Stable-Baselines3 A2C on exactly our envs and network, for a side-by-side throughput benchmark.

The pieces live in :mod:`mpac.peers.sb3` (where ``algo=sb3_a2c`` trains with them; its docstring
maps every setting): :class:`OurVecEnv` (one of our vector envs as an SB3 ``VecEnv``: the same
emulators and preprocessing), :class:`SharedMLP` (our 2x512 trunk; ALE uses SB3's ``NatureCNN``,
the same layers as ours) and :func:`make_sb3_a2c` (orthogonal init as ours, Adam with our lr and
eps, n_steps 5, gamma 0.99, n-step returns, our entropy and value coefficients and gradient clip).

Stable-Baselines3 is a core dependency of the project (``pip install -e .`` installs it).
"""

from mpac.peers.sb3 import OurVecEnv, SharedMLP, make_sb3_a2c

__all__ = ["OurVecEnv", "SharedMLP", "make_sb3_a2c"]
