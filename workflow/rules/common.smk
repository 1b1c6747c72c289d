# Cells, paths and arguments: everything here comes from sweeps/*.yaml via mpac.report.sweeps.
import shlex
from pathlib import Path

from mpac.report.cost import env_info, run_seconds, runtime_minutes
from mpac.report.sweeps import (
    REPRODUCTION,
    Cell,
    budget_overrides,
    load_sweeps,
    parse_seeds,
    train_overrides,
)

PLAN = load_sweeps(config["sweeps"])
SCALE = config["scale"]
RESULTS = config["results"]
SEEDS = None if config.get("seeds") is None else parse_seeds(config["seeds"])
DEVICE = config["device"]
FIGURES = [name for name, sweep in PLAN.sweeps.items() if sweep.kind != "table"]
TABLES = [name for name, sweep in PLAN.sweeps.items() if sweep.kind == "table"]
RUN_FILES = ("metrics.csv", "summary.json", "config.yaml")
ALL_ENVS = sorted({env for sweep in PLAN.sweeps.values() for env in sweep.envs})
CLASSIC_ENVS = [e for e in ALL_ENVS if env_info(e)[0] == "classic"]
ATARI_ENVS = [e for e in ALL_ENVS if env_info(e)[0] == "atari"]
MEM_MB = {"classic": 2000, "atari": 6000}
REPORT = "paper/REPRODUCTION.md"  # committed, with its figures in paper/reproduction/


wildcard_constraints:
    scale="smoke|small|paper",
    variant="[a-z0-9][a-z0-9-]*",
    seed=r"\d+",


def artefact_scale(artefact, scale=SCALE):
    """The configured scale, or (the default, `reproduction`) the sweep's own reproduce_at."""
    return PLAN.scale_of(artefact, scale)


def run_dir(env, variant, seed, scale):
    return f"{RESULTS}/{scale}/runs/{env}/{variant}/seed{seed}"


def cell_files(artefact, scale=SCALE):
    """The run files an artefact reads, for its scale and the configured seeds."""
    scale = artefact_scale(artefact, scale)
    return [f"{run_dir(c.env, c.variant.id, c.seed, scale)}/{name}"
            for c in PLAN.cells(scale, SEEDS, [artefact]) for name in RUN_FILES]


def demos_file(env, scale):
    return f"{RESULTS}/{scale}/demos/{env}/demos.npz"


def expert_policy(env, scale):
    return f"{RESULTS}/{scale}/experts/{env}/policy.pt"


def run_is_complete(wildcards):
    base = Path(run_dir(wildcards.env, wildcards.variant, wildcards.seed, wildcards.scale))
    return all((base / name).exists() for name in RUN_FILES)


def train_demos(wildcards):
    """A finished run does not depend on its demonstration file (which is not committed).

    Without this, a fresh clone would plan the expert and the demonstrations again, and with
    them every run that used them. A run that is still to do depends on the file as usual.
    """
    variant = PLAN.variant(wildcards.variant)
    if not variant.needs_demos or run_is_complete(wildcards):
        return []
    return [demos_file(wildcards.env, wildcards.scale)]


def train_args(wildcards):
    """mpac.train overrides that determine the result: the params that trigger a rerun."""
    variant = PLAN.variant(wildcards.variant)
    cell = Cell(wildcards.env, variant, int(wildcards.seed))
    demos = demos_file(wildcards.env, wildcards.scale) if variant.needs_demos else None
    budget = PLAN.budget(wildcards.env, wildcards.scale)
    return shlex.join(train_overrides(cell, wildcards.scale, budget, demos))


def train_runtime(wildcards):
    variant = PLAN.variant(wildcards.variant)
    budget = PLAN.budget(wildcards.env, wildcards.scale)
    return runtime_minutes(run_seconds(wildcards.env, budget, variant.preferences))


def expert_args(wildcards):
    source = PLAN.demo_sources[wildcards.env]
    args = [f"env={wildcards.env}", f"seed={source.expert_seed}", f"scale={wildcards.scale}",
            *budget_overrides(source.expert_budgets[wildcards.scale]), *source.expert_overrides]
    return shlex.join(args)


def expert_runtime(wildcards):
    source = PLAN.demo_sources[wildcards.env]
    return runtime_minutes(run_seconds(wildcards.env, source.expert_budgets[wildcards.scale]))


def demo_args(wildcards):
    source = PLAN.demo_sources[wildcards.env]
    size = source.demo_size[wildcards.scale]
    args = [f"env={wildcards.env}", f"seed={source.demo_seed}",
            *[f"{key}={value}" for key, value in size.items()]]
    return shlex.join(args)


def table_files(artefact="table1"):
    scale = artefact_scale(artefact)
    return [f"{RESULTS}/{scale}/tables/{artefact}.{ext}" for ext in ("md", "tex", "csv")]


def figure_files(artefact):
    scale = artefact_scale(artefact)
    return [f"{RESULTS}/{scale}/figures/{artefact}.{ext}" for ext in ("pdf", "png")]


def report_params(artefact):
    """What an artefact is made from, beyond its input files: the params that trigger a remake."""
    sweep = PLAN.sweeps[artefact]
    scale = artefact_scale(artefact)
    seeds = SEEDS if SEEDS is not None else sweep.seeds[scale]
    return {"seeds": ",".join(map(str, seeds)), "budget": sweep.budgets[scale], "scale": scale}
