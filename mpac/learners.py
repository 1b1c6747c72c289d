"""Which learner trains each algo: ``{algo: (module, class)}``.

One table, read by :mod:`mpac.train` to build a run's learner and by :mod:`mpac.identity` to
know which code a run executes. A learner's module is imported only when a run asks for its
algo, so a Stable-Baselines3 run's identity does not cover our trainer, nor ours the peer's.
"""

from __future__ import annotations

import importlib

OURS = ("mpac.trainer", "Trainer")  # A2C and M-PAC (mpac/conf/algo/a2c.yaml, mpac.yaml)
PEERS = {  # another library's algorithm, and how to install it
    "sb3_a2c": (("mpac.peers.sb3", "SB3A2C"), "pip install -e '.[bench]'"),
    "sb3_ppo": (("mpac.peers.sb3_ppo", "SB3PPO"), "pip install -e '.[bench]'"),
}


def learner_module(algo: str) -> str:
    """The module of the learner that trains ``algo``."""
    return PEERS[algo][0][0] if algo in PEERS else OURS[0]


def learner_class(algo: str) -> type:
    """The learner class of ``algo``, its module imported now."""
    module, name = PEERS[algo][0] if algo in PEERS else OURS
    return getattr(importlib.import_module(module), name)
