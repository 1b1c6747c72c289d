"""Train one run: ``python -m mpac.train env=pendulum algo=mpac seed=0 run_dir=runs/x``.

Any Hydra override of ``mpac/conf`` works (``preferences=[entropy,conserve]``,
``preferences.entropy.threshold=1.5``, ``budget.epochs=3``, ``device=cpu``). ``--cfg`` prints the
resolved config and exits. Bad input exits with status 2 and one line, before ``run_dir`` exists.

A ``run_dir`` that holds a finished run or a checkpoint of another config (or of other code) is
refused, status 2; ``--overwrite`` replaces it. This config's finished run there is done (status
0, nothing trained; ``--overwrite`` trains it again), and its checkpoint is resumed, with
``--overwrite`` too. Ctrl-C or SIGTERM ends with one line saying the epoch reached (status 130 or
143): the checkpoint is whole, and the same command resumes from it.

Writes to ``run_dir`` (:mod:`mpac.runfiles`): ``config.yaml`` (resolved), ``metrics.csv`` (a row
per evaluation), ``checkpoint.pt`` while it trains (a killed run resumes from it),
``summary.json`` (the final score and what made it) and ``policy.pt`` (the final policy).
``algo=sb3_a2c`` trains Stable-Baselines3's A2C with our a2c's settings (:mod:`mpac.peers.sb3`).
This module is the command line: it picks the learner for the algo and hands it to the run
driver, :func:`mpac.run.run`.
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from mpac.config import ConfigError, compose_config
from mpac.learner import Learner, NonFiniteError
from mpac.learners import PEERS, learner_class
from mpac.run import run
from mpac.runfiles import CHECKPOINT, occupant, peek_checkpoint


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
    return run(built_learner(cfg), cfg, started=started)


def built_learner(cfg: DictConfig) -> Learner:
    """:func:`make_learner`, with the ValueError an env or a preference raises while it is built
    as a ConfigError: that is how they refuse a config (README, "Adding a preference"), and
    nothing has been written yet."""
    try:
        return make_learner(cfg)
    except ConfigError:
        raise
    except ValueError as exc:
        lines = str(exc).strip().splitlines() or [type(exc).__name__]
        raise ConfigError(lines[0]) from exc


class Terminated(BaseException):
    """SIGTERM, raised where the run is, as Ctrl-C raises KeyboardInterrupt (so that every
    ``finally`` runs and no half-written file is left)."""


@contextmanager
def terminate_as_exception() -> Iterator[None]:
    def raise_terminated(signum: int, frame: object) -> None:
        raise Terminated

    previous = signal.signal(signal.SIGTERM, raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def interrupted_line(cfg: DictConfig, how: str) -> str:
    """What an interrupted run leaves: the epoch its checkpoint holds, and how to go on."""
    path = Path(cfg.run_dir) / CHECKPOINT
    epoch = (peek_checkpoint(path.parent) or {}).get("epoch")
    if epoch is None:
        return (f"mpac.train: {how} before epoch 1 of {cfg.budget.epochs} ended; the same "
                f"command starts the run again")  # fmt: skip
    return (f"mpac.train: {how} after epoch {epoch} of {cfg.budget.epochs} ({path} holds it); "
            f"the same command resumes from there")  # fmt: skip


OVERWRITE = "--overwrite"  # replace what run_dir holds (a finished run, another config's files)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    show_cfg, overwrite = "--cfg" in args, OVERWRITE in args
    args = [a for a in args if a not in ("--cfg", OVERWRITE)]
    try:
        cfg = compose_config(args)
    except ConfigError as exc:
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    if show_cfg:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    there = occupant(Path(cfg.run_dir), cfg)
    if there.kind == "done" and not overwrite:
        print(f"mpac.train: {cfg.run_dir} holds this run, finished ({there.what}); nothing to "
              f"do ({OVERWRITE} trains it again)", file=sys.stderr)  # fmt: skip
        return 0
    if there.kind == "other" and not overwrite:
        print(f"mpac.train: error: run_dir {cfg.run_dir} holds {there.what}; choose another "
              f"run_dir, or add {OVERWRITE} to replace it", file=sys.stderr)  # fmt: skip
        return 2
    try:
        with terminate_as_exception():
            train(cfg)
    except ConfigError as exc:  # e.g. a preference that refuses its demonstration file
        print(f"mpac.train: error: {exc}", file=sys.stderr)
        return 2
    except NonFiniteError as exc:
        print(f"mpac.train: numerical fault: {exc}; no result published", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(interrupted_line(cfg, "interrupted"), file=sys.stderr)
        return 128 + signal.SIGINT
    except Terminated:
        print(interrupted_line(cfg, "terminated"), file=sys.stderr)
        return 128 + signal.SIGTERM
    return 0


if __name__ == "__main__":
    sys.exit(main())
