"""Where the workflow's files live under the results folder: one function per kind of file.

Snakemake's rules call these with wildcards (``run_dir(RESULTS, "{scale}", "{env}", ...)``) and
the report with values, so a path is spelled once.
"""

from __future__ import annotations

from pathlib import Path

RUN_FILES = ("metrics.csv", "summary.json", "config.yaml")  # what a finished run leaves (committed)


def run_dir(results: str | Path, scale: str, env: str, variant: str, seed: int | str) -> str:
    """``results/<scale>/runs/<env>/<variant>/seed<s>``: one training run (a cell)."""
    return f"{results}/{scale}/runs/{env}/{variant}/seed{seed}"


def expert_dir(results: str | Path, scale: str, env: str) -> str:
    """The A2C expert an env's demonstrations are recorded from (not committed)."""
    return f"{results}/{scale}/experts/{env}"


def demos_file(results: str | Path, scale: str, env: str) -> str:
    """An env's demonstration file (not committed)."""
    return f"{results}/{scale}/demos/{env}/demos.npz"
