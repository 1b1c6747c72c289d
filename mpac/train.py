"""Train one run: ``python -m mpac.train env=pendulum algo=mpac seed=0 run_dir=runs/x``.

Any Hydra override of ``mpac/conf`` works (``preferences=[entropy,conserve]``,
``preferences.entropy.threshold=1.5``, ``budget.epochs=3``, ``device=cpu``). ``--cfg`` prints the
resolved config and exits. Bad input exits with status 2 and one line, before ``run_dir`` exists.

Writes to ``run_dir`` (:mod:`mpac.runfiles`): ``config.yaml`` (resolved), ``metrics.csv`` (a row
per evaluation), ``checkpoint.pt`` while it trains (a killed run resumes from it),
``summary.json`` (the final score and what made it) and ``policy.pt`` (the final policy).
``algo=sb3_a2c`` trains Stable-Baselines3's A2C with our a2c's settings (:mod:`mpac.peers.sb3`).
This module is the command line: it picks the learner for the algo and hands it to the run
driver, :func:`mpac.run.run`.
"""

from __future__ import annotations

import sys
import time

from omegaconf import DictConfig, OmegaConf

from mpac.config import ConfigError, compose_config
from mpac.learner import Learner, NonFiniteError
from mpac.learners import PEERS, learner_class
from mpac.run import run


def make_learner(cfg: DictConfig) -> Learner:
    """The learner for ``cfg.algo`` (:mod:`mpac.learners`): a peer's, or our trainer (``a2c``,
    ``mpac``). It builds envs and networks, and so refuses bad input, before anything is
    written; ConfigError where a peer's library is not installed."""
    try:
        return learner_class(cfg.algo.name)(cfg)
    except ModuleNotFoundError as exc:
        peer = PEERS.get(cfg.algo.name)
        if peer is None or (exc.name or "").partition(".")[0] != "stable_baselines3":
            raise
        raise ConfigError(
            f"algo={cfg.algo.name} needs Stable-Baselines3, which is not installed: {peer[1]}"
        ) from exc


def train(cfg: DictConfig) -> dict:
    """Train a validated config to ``run_dir`` (resuming from its checkpoint if there is one);
    returns the summary (:func:`mpac.run.run`)."""
    started = time.perf_counter()
    return run(make_learner(cfg), cfg, started=started)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    show_cfg = "--cfg" in args
    args = [a for a in args if a != "--cfg"]
    try:
        cfg = compose_config(args)
    except ConfigError as exc:
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    if show_cfg:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    try:
        train(cfg)
    except ConfigError as exc:  # e.g. a preference that refuses its demonstration file
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    except NonFiniteError as exc:
        print(f"mpac.train: numerical fault: {exc}; no result published", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
