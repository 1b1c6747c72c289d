"""The gain of each piece of the trainer speed-up patch, measured side by side in one process.

    python -m bench.ablate [--envs pendulum,pong] [--repeats 5] [--seconds 3] [--threads 1]

Builds of the trainer, each for A2C and M-PAC (entropy + conserve), and for A2C with
``precision=bf16`` where the piece is about bf16: ``current`` (``mpac/trainer.py``), ``prepatch``
(``bench/trainer_speedups.patch`` reversed: the trainer before it), and each of
``bench/patches/*.patch`` applied to a copy: ``without_<piece>`` (leave one piece out) and
``fused_adam`` (an optional further step that is not bit-identical). ``time_vs_current`` is the
median over rounds of the build's time per update over the current trainer's, in the same round:
``without_<piece>`` > 1 is that piece's gain. Writes ``results/bench/ablation.{csv,md}``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

import mpac.trainer
from bench.throughput import PATCH, ROOT, base_overrides, load_patched_trainer, measure, trainer_row

PIECES = Path(__file__).resolve().parent / "patches"
ALGOS = {"a2c": ["algo=a2c"], "mpac-ec": ["algo=mpac", "preferences=[entropy,conserve]"],
         "a2c-bf16": ["algo=a2c", "precision=bf16"]}  # fmt: skip
BOTH = ("current", "prepatch")  # the builds measured in fp32 and in bf16
BF16_ONLY = "without_bf16_channels_last"


def builds() -> dict[str, object]:
    found = {"current": mpac.trainer}
    prepatch = load_patched_trainer(PATCH, reverse=True)
    if prepatch is not None:
        found["prepatch"] = prepatch
    for patch in sorted(PIECES.glob("*.patch")):
        module = load_patched_trainer(patch)
        if module is not None:
            found[patch.stem] = module
    return found


def main(argv: list[str] | None = None) -> pd.DataFrame:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", default="pendulum,pong")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    torch.set_num_threads(args.threads)
    entries = []
    modules = builds()
    for env in args.envs.split(","):
        rows = {}
        for algo, overrides in ALGOS.items():
            bf16 = algo.endswith("bf16")
            for name, module in modules.items():
                if bf16 != (name == BF16_ONLY) and name not in BOTH:
                    continue
                cfg = [*base_overrides(env, args.threads), *overrides]
                rows[(algo, name)] = trainer_row(f"{algo}/{name}", module, cfg)
        measure(list(rows.values()), args.repeats, args.seconds, args.threads, None)
        for (algo, name), row in rows.items():
            base = rows[(algo, "current")]
            ratio = [t / b for b, t in zip(base.times, row.times, strict=True)]
            ratio_cpu = [t / b for b, t in zip(base.cpu, row.cpu, strict=True)]
            entries.append({"env": env, "algo": algo, "patch": name,
                            "ms_per_update": 1e3 * float(np.median(row.times)),
                            "sps": row.steps / float(np.median(row.times)),
                            "time_vs_current": float(np.median(ratio)),
                            "min": float(min(ratio)), "max": float(max(ratio)),
                            "cpu_time_vs_current": float(np.median(ratio_cpu)),
                            "repeats": len(row.times), "updates": row.updates})  # fmt: skip
    table = pd.DataFrame(entries)
    args.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out / "ablation.csv", index=False)
    command = " ".join(["python -m bench.ablate", *(sys.argv[1:] if argv is None else argv)])
    text = f"# Trainer patch ablation\n\nCommand: `{command}`\n\n"
    text += table.to_markdown(index=False, floatfmt=".3f") + "\n"
    (args.out / "ablation.md").write_text(text)
    print(text)
    return table


if __name__ == "__main__":
    main()
