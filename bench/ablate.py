"""The gain of each piece of the trainer speed-up patch, measured side by side in one process.

    python -m bench.ablate [--envs pendulum,pong] [--repeats 5] [--seconds 3] [--threads 1]

Rows: our trainer as it is, with each of ``bench/patches/*.patch`` alone, and with the combined
``bench/trainer_speedups.patch``; each for A2C and M-PAC (entropy + conserve), and with
``precision=bf16`` for the bf16-only pieces. ``speedup`` is the median over rounds of the
unpatched row's time per update over the row's. Writes ``results/bench/ablation.{csv,md}``.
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
BOTH = ("none", "trainer_speedups")  # the builds measured in fp32 and in bf16


def builds() -> dict[str, object]:
    found = {"none": mpac.trainer}
    for patch in [*sorted(PIECES.glob("*.patch")), PATCH]:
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
                if bf16 != (name == "bf16_channels_last") and name not in BOTH:
                    continue
                cfg = [*base_overrides(env, args.threads), *overrides]
                rows[(algo, name)] = trainer_row(f"{algo}/{name}", module, cfg)
        measure(list(rows.values()), args.repeats, args.seconds, args.threads, None)
        for (algo, name), row in rows.items():
            base = rows[(algo, "none")]
            ratio = [b / t for b, t in zip(base.times, row.times, strict=True)]
            entries.append({"env": env, "algo": algo, "patch": name,
                            "ms_per_update": 1e3 * float(np.median(row.times)),
                            "sps": row.steps / float(np.median(row.times)),
                            "speedup": float(np.median(ratio)),
                            "speedup_min": float(min(ratio)), "speedup_max": float(max(ratio)),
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
