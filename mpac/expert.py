"""Train an A2C expert: ``python -m mpac.expert env=pendulum seed=0 run_dir=runs/expert``.

The paper's demonstrations come from "a pre-trained policy trained using A2C" (Section 5.1; it
averaged about -195 on Pendulum). This is ``mpac.train`` with ``algo=a2c`` fixed and no
preferences, so an expert is trained exactly like the A2C baseline; any other ``mpac.train``
override works (``scale=paper``, ``budget.epochs=3``, ``device=cpu``, ``--cfg``).

The expert checkpoint is ``<run_dir>/policy.pt``; feed it to ``python -m mpac.demos``. Bad input
exits with status 2 and one line, before ``run_dir`` exists.

On Pendulum every run, the expert included, learns from rewards scaled by 0.1 (the env's
``hparams.reward_scale``): unscaled, A2C with the paper's classic-control settings does not learn
the swing-up in the paper's budget (seed 0: -1399 after 800k steps); scaled, it reaches the
paper's expert band (paper/DEMONSTRATIONS.md). The paper says only "trained using A2C".
"""

from __future__ import annotations

import re
import sys

from mpac import train as train_app

FIXED = ("algo=a2c", "preferences=[]")


def expert_overrides(args: list[str]) -> list[str]:
    """The user's overrides with the algorithm pinned to A2C (an expert has no preferences)."""
    for arg in args:
        if re.match(r"^[+~]*(algo|preferences)=", arg):
            raise ValueError(f"mpac.expert trains A2C; {arg!r} cannot be overridden")
    return [*FIXED, *args]


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    try:
        overrides = expert_overrides(args)
    except ValueError as exc:
        print(f"mpac.expert: error: {exc}", file=sys.stderr)
        return 2
    return train_app.main(overrides)


if __name__ == "__main__":
    sys.exit(main())
