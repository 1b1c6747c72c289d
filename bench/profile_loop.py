"""Profile our training loop (collect + update, no evaluation) with cProfile.

python -m bench.profile_loop pendulum [--updates 300] [--algo a2c] [--threads 1] [--patched]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats

import torch

from bench.throughput import base_overrides, load_patched_trainer
from mpac.config import compose_config


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env")
    parser.add_argument("--updates", type=int, default=300)
    parser.add_argument("--algo", default="a2c")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--patched", action="store_true")
    parser.add_argument("--top", type=int, default=30)
    parser.add_argument("--extra", nargs="*", default=[])
    args = parser.parse_args(argv)
    if args.patched:
        module = load_patched_trainer()
    else:
        import mpac.trainer as module
    cfg = compose_config([*base_overrides(args.env, args.threads), f"algo={args.algo}",
                          *args.extra])  # fmt: skip
    trainer = module.Trainer(cfg)
    torch.set_num_threads(args.threads)
    stats = module.EpochStats()
    for _ in range(5):
        trainer.update(trainer.collect(stats), stats)
    profile = cProfile.Profile()
    profile.enable()
    for _ in range(args.updates):
        trainer.update(trainer.collect(stats), stats)
    profile.disable()
    pstats.Stats(profile).sort_stats("tottime").print_stats(args.top)
    pstats.Stats(profile).sort_stats("cumulative").print_stats(args.top)


if __name__ == "__main__":
    main()
