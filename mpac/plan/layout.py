"""Where the workflow's files live under the results folder: one function per kind of file.

Snakemake's rules call these with wildcards (``run_dir(RESULTS, "{scale}", "{env}", ...)``) and
the report with values, so a path is spelled once.
"""

from __future__ import annotations

from pathlib import Path

RUN_FILES = ("metrics.csv", "summary.json", "config.yaml")  # what a finished run leaves (committed)
# beside them, committed too: its identity marker, identity-<id>.json (mpac.plan.current)
# the marker of the scheme before identities, which mpac.plan.vouch carries over
LEGACY_PREFIX = "numerics-"
STAGING_SUFFIX = ".staging"
PRODUCTS = ("runs", "experts", "demos")  # a scale's folders, as the functions below spell them


def staging_dir(run_dir: str | Path) -> str:
    """Where a job trains before its files are moved into ``run_dir`` (so a failed rerun leaves
    the earlier result in place; not committed). A killed job resumes from its checkpoint here."""
    return f"{run_dir}{STAGING_SUFFIX}"


def run_dir(results: str | Path, scale: str, env: str, variant: str, seed: int | str) -> str:
    """``results/<scale>/runs/<env>/<variant>/seed<s>``: one training run (a cell)."""
    return f"{results}/{scale}/runs/{env}/{variant}/seed{seed}"


def expert_dir(results: str | Path, scale: str, env: str) -> str:
    """The A2C expert an env's demonstrations are recorded from (not committed)."""
    return f"{results}/{scale}/experts/{env}"


def demos_file(results: str | Path, scale: str, env: str) -> str:
    """An env's demonstration file (not committed)."""
    return f"{results}/{scale}/demos/{env}/demos.npz"


def portable(path: str | Path) -> str:
    """An absolute path into a results folder, from that folder's own name on
    (``/home/me/mpac/results/paper/runs/...`` -> ``results/paper/runs/...``), so a committed
    config names no machine's folders; any other path as given."""
    path = Path(path)
    if path.is_absolute():
        for folder in path.parents:
            if folder.name in PRODUCTS and len(folder.parents) >= 3:
                return path.relative_to(folder.parents[2]).as_posix()
    return str(path)
