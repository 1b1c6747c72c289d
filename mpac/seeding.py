"""Every seed a run hands out, from one place: ``RunSeeds(cfg.seed).one("init")``.

A run's seed ``s`` owns the block of integers ``[s * BLOCK, (s + 1) * BLOCK)``; a named stream
owns a fixed range of slots in that block (``STREAMS``), and its i-th seed is
``s * BLOCK + offset + i``. This map is injective, so two runs of different seeds, or two
streams (or two indices of one stream) of one run, never hand out the same integer.

Why not ``numpy.random.SeedSequence(s).spawn(...)``: its children are hashes, and two of our
consumers keep only 32 bits of a seed. torch's CPU generator seeds its mt19937 from the low 32
bits (``manual_seed(1)`` and ``manual_seed(1 + 2**32)`` draw alike), and ale-py's emulators take
an int32 (-1 meaning unseeded). 10^6 runs of ~40 seeds hashed into 2^31 values would collide
by the hundred thousand (birthday bound); a block per seed cannot. Every seed stays below 2^31,
so any consumer (ALE, torch, ``np.random.seed``, gymnasium, which passes it to a SeedSequence)
takes it as given. ``BLOCK`` is the largest block for which seeds 0..10^6 fit under 2^31.

The slots are written out, not derived from the order of ``STREAMS``: a stream added later
takes free slots and leaves every other seed as it was. Written down in paper/CHOICES.md.
"""

from __future__ import annotations

import random

import numpy as np
import torch

MAX_SEED = 10**6  # the seeds for which distinctness is guaranteed (config rejects larger)
BLOCK = 2147  # (MAX_SEED + 1) * BLOCK <= 2**31 - 1
# name -> (first slot, number of slots). Singletons first; never move a stream once runs use it.
STREAMS: dict[str, tuple[int, int]] = {
    "python": (0, 1),  # random.seed (nothing draws from it today)
    "numpy": (1, 1),  # np.random.seed (nothing draws from it today)
    "init": (2, 1),  # torch's global RNG while the networks are built
    "actions": (3, 1),  # torch's global RNG from then on: action sampling, dropout
    "eval_actions": (4, 1),  # the evaluation's own generator
    "sb3": (5, 1),  # the SB3 peer's one seed (its init and sampling, Python, NumPy)
    "demo_actions": (6, 1),  # mpac.demos: the recorded policy's sampling
    "demo_env": (7, 1),  # mpac.demos and mpac.record: the recording env
    # each preference's own streams, 8 slots per preference from 16 on
    "gail.sampler": (16, 1),  # demonstration minibatches
    "gail.init": (17, 1),  # the discriminator and R_gail's value head
    "reference.sampler": (24, 1),  # demonstration minibatches (ALE: shared trunk)
    "reference.init": (25, 1),  # the cloned reference network (classic control)
    "reference.bc": (26, 1),  # behaviour cloning's shuffles
    "train_envs": (80, 128),  # training env i
    "eval_envs": (208, 128),  # evaluation env i
    # envs that cannot be snapshotted (ALE), re-seeded on resume: index epoch * num_envs + i
    "resume_train_envs": (336, BLOCK - 336),
}


class RunSeeds:
    """The seeds of the run with seed ``seed``."""

    def __init__(self, seed: int):
        if not 0 <= seed <= MAX_SEED:
            raise ValueError(f"seed must be in 0..{MAX_SEED}, got {seed}")
        self.seed = int(seed)

    def many(self, name: str, n: int, start: int = 0) -> list[int]:
        """Seeds ``start .. start + n - 1`` of stream ``name``."""
        first, size = STREAMS[name]
        if start < 0 or start + n > size:
            raise ValueError(f"seed stream {name} has {size} seeds, not {start}..{start + n - 1}")
        base = self.seed * BLOCK + first + start
        return list(range(base, base + n))

    def one(self, name: str) -> int:
        return self.many(name, 1)[0]

    def generator(self, name: str) -> torch.Generator:
        return torch.Generator().manual_seed(self.one(name))

    def seed_globals(self) -> None:
        """Seed Python's, NumPy's and torch's global RNGs (torch for building the networks)."""
        random.seed(self.one("python"))
        np.random.seed(self.one("numpy"))
        torch.manual_seed(self.one("init"))
