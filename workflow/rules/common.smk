# Cells, paths and arguments: everything here comes from sweeps/*.yaml via mpac.plan, and every
# path from mpac.plan.layout.
import hashlib
import shlex
import sys
from functools import cache
from pathlib import Path

from mpac.plan import layout
from mpac.plan.check import check_variants
from mpac.plan.current import (
    Expected,
    demos_overrides,
    demos_recorded,
    expert_overrides,
    run_state,
    stale_lines,
    state,
)
from mpac.plan.cost import env_info, run_seconds, runtime_minutes
from mpac.plan.sweeps import (
    FIGURE_KINDS,
    REPRODUCTION,
    SCALES,
    Cell,
    SweepError,
    load_sweeps,
    parse_seeds,
    train_overrides,
)
from mpac.report.studied import studied_artefacts

SCALE = config["scale"]
# Every sweep, the user's (sweeps/user/) included; a sweep that cannot be run is set aside with
# its one-line reason (PLAN.broken), and so is one whose variants do not compose as mpac.train
# would compose them (mpac/plan/check.py): its targets refuse with that line, before anything is
# deleted or run, and the other sweeps plan as usual.
try:
    PLAN = load_sweeps(config["sweeps"], user=True, keep_broken=True)
except SweepError as _error:  # what no sweep can do without (demonstrations.yaml): one line
    print(_error, file=sys.stderr)
    sys.exit(2)
# WARNINGS: per sweep, lines that stand as long as it does (a threshold that cannot bind), said
# when the sweep is planned (warn_when_planned) or linted, not at every invocation
_errors, WARNINGS = check_variants(PLAN, lambda name: PLAN.scale_of(name, SCALE))
PLAN = PLAN.without(_errors)
_names = (*PLAN.sweeps, *PLAN.broken)
PAPER = sorted(n for n in _names if Path(config["sweeps"], f"{n}.yaml").exists())  # sweeps/
USER = sorted(n for n in _names if n not in PAPER)  # sweeps/user/
RESULTS = config["results"]
SEEDS = None if config.get("seeds") is None else parse_seeds(config["seeds"])
DEVICE = config["device"]
# mpac.train's logger= override: csv always (metrics.csv is the source of truth), then what
# --config logger= adds; in the shell line, not in params, so not part of a run's identity.
_loggers = [config["logger"]] if isinstance(config["logger"], str) else config["logger"]
LOGGER = shlex.quote("logger=[" + ",".join(dict.fromkeys(["csv", *_loggers])) + "]")
FIGURES = [name for name, sweep in PLAN.sweeps.items() if sweep.kind in FIGURE_KINDS]  # user's too
TABLES = [name for name, sweep in PLAN.sweeps.items() if sweep.kind == "table"]
# the robustness study (mpac/report/readings.yaml): a claim x reading table from its runs and the
# baselines' (they are not its inputs: `robustness` plans only its own runs)
STUDIES = [name for name, sweep in PLAN.sweeps.items() if sweep.kind == "robustness"]
# Per job, by env kind, from measured needs (/usr/bin/time -v, smoke runs, one thread, 2026-12):
# peak RSS 345 MB for Pendulum M-PAC (8 envs), 468 MB for Pong M-PAC (16 ALE envs); a run's
# folder and its staging copy hold at most two checkpoints of 13 MB (the Nature CNN) and the
# logs. Requests: about 3-4x the peaks (room for a demonstration file), and disk to match.
MEM_MB = {"classic": 1000, "atari": 2000}
DISK_MB = {"classic": 100, "atari": 500}
REPORT = "paper/REPRODUCTION.md"  # committed, with its figures in paper/reproduction/
REPORT_FIGURES = "paper/reproduction"
REPORT_CODE = sorted(str(p) for pattern in ("*.py", "templates/*.j2")
                     for p in Path(workflow.basedir, "mpac", "report").glob(pattern))  # fmt: skip
# What else the report reads (outside paper/reproduction/, which the rule empties), each only
# where it is committed: the verdicts under the previous rules and before the rerun, and the
# precision evidence
REPORT_BEFORE = [p for p in ("paper/claims_previous_rules.json", "paper/claims_before_rerun.json")
                 if Path(p).exists()]  # fmt: skip
REPORT_BENCH = [p for p in (f"{RESULTS}/bench/precision_ale{s}.csv" for s in ("", "_curves"))
                if Path(p).exists()]  # fmt: skip
# Path patterns of the rules, from the one function per path (the wildcards fill them)
RUN = layout.run_dir(RESULTS, "{scale}", "{env}", "{variant}", "{seed}")
EXPERT = layout.expert_dir(RESULTS, "{scale}", "{env}")
DEMOS = layout.demos_file(RESULTS, "{scale}", "{env}")
# What each product is expected to be (mpac/identity.py, mpac/plan/current.py), from the planning
# environment's code, configs and libraries: plan and run in one environment (docs/WORKFLOW.md).
# A product is done only with the marker of its expected identity: after a change to what
# decides some runs' numbers exactly those runs are planned again; after a change to the
# report, docs, tests or comments none is.
EXPECTED = Expected(PLAN, RESULTS)
IDENTITY = r"[0-9a-f]{16}(\.remade)?"


wildcard_constraints:
    scale="|".join(SCALES),
    variant="[a-z0-9][a-z0-9-]*",
    seed=r"\d+",
    identity=IDENTITY,


def refuse_if_broken(artefacts):
    """An input function that ends the plan with the first broken sweep's line (exit 2, a file
    to fix): as an input of a target, it is called only when that target is asked for."""
    broken = [PLAN.broken[a] for a in artefacts if a in PLAN.broken]

    def refuse(wildcards):
        if broken:
            print(broken[0], file=sys.stderr)
            sys.exit(2)
        return []

    return refuse


_WARNED = set()  # the artefacts whose WARNINGS have been said


def warn_when_planned(artefact):
    """An input function that says the artefact's WARNINGS, once, when its rule is planned."""

    def warn(wildcards):
        if artefact not in _WARNED:
            _WARNED.add(artefact)
            for line in WARNINGS.get(artefact, []):
                print(f"warning: {line}", file=sys.stderr)
        return []

    return warn


def sweeps_dir(wildcards):
    """The sweeps folder, for mpac.report (which reads the user's sweeps there too)."""
    return config["sweeps"]


def paper_run_files():
    """The files of every paper run the report reads (a run without a marker still counts)."""
    return [f"{layout.run_dir(RESULTS, scale, c.env, c.variant.id, c.seed)}/{name}"
            for a in PAPER if a in PLAN.sweeps
            for scale in [artefact_scale(a, REPRODUCTION)]
            for c in PLAN.cells(scale, None, [a]) for name in layout.RUN_FILES]


def report_runs(wildcards):
    """`report` only aggregates: with runs missing it names them and stops (exit 1) rather than
    plan their training. Its inputs are no run files, so nothing it reads is ever remade; the
    runs' contents are in its params (made_from), so a changed run remakes it."""
    files = paper_run_files()
    missing = sorted({str(Path(f).parent) for f in files if not Path(f).exists()})
    if missing:
        sys.exit(
            f"report: {len(missing)} runs are missing ({', '.join(missing[:3])}"
            f"{', ...' if len(missing) > 3 else ''}); make them first: snakemake --cores N all"
        )
    return []


def report_digest(wildcards):
    """What the report is made from: the runs, the sweeps, the published table and the report's
    code. A function of the wildcards only: Snakemake compares no param derived from input."""
    sweeps = [str(PLAN.sweeps[a].path) for a in PAPER if a in PLAN.sweeps]
    made_from = [*sweeps, "paper/published_table1.csv", *REPORT_BEFORE, *REPORT_BENCH]
    return digest([*paper_run_files(), *made_from, *REPORT_CODE])


def artefact_scale(artefact, scale=SCALE):
    """The configured scale, or (the default, `reproduction`) the sweep's own reproduce_at."""
    return PLAN.scale_of(artefact, scale)


def run_dir(wildcards):
    return layout.run_dir(RESULTS, wildcards.scale, wildcards.env, wildcards.variant, wildcards.seed)


def artefact_seeds(artefact, scale):
    """The seeds an artefact runs at ``scale``: --config seeds, else its sweep's; a study runs
    its sweep's own seeds or a subset of them (its readings are set against the baseline on
    those, and mpac.report refuses others), so other seeds do not apply to it."""
    own = PLAN.sweeps[artefact].seeds[scale]
    if SEEDS is None or (artefact in STUDIES and not set(SEEDS) <= set(own)):
        return own
    return SEEDS


for _study in STUDIES:
    _own = artefact_seeds(_study, artefact_scale(_study))
    if SEEDS is not None and _own != SEEDS:
        WARNINGS.setdefault(_study, []).append(
            f"--config seeds does not apply to {_study}, which runs seeds "
            f"{','.join(map(str, _own))} ({PLAN.sweeps[_study].path})")  # fmt: skip


def cell_of(scale, env, variant_id, seed):
    return Cell(env, PLAN.variant(variant_id), int(seed))


@cache
def cell_state(scale, cell):
    """A run's state (mpac/plan/current.py): the marker to ask for, and why it is not current."""
    folder = layout.run_dir(RESULTS, scale, cell.env, cell.variant.id, cell.seed)
    demos = layout.demos_file(RESULTS, scale, cell.env) if cell.variant.needs_demos else None
    return run_state(EXPECTED.run(scale, cell), folder, demos)


def cell_files(artefact, scale=SCALE):
    """The identity markers of the runs an artefact reads, for its scale and seeds: a run whose
    marker is not the one asked for is trained (mpac/plan/current.py)."""
    scale = artefact_scale(artefact, scale)
    seeds = artefact_seeds(artefact, scale)
    return [f"{layout.run_dir(RESULTS, scale, c.env, c.variant.id, c.seed)}/"
            f"{cell_state(scale, c).marker}" for c in PLAN.cells(scale, seeds, [artefact])]  # fmt: skip


def beside_files(artefact):
    """The run markers of the tables printed beside ``artefact``'s (sweeps: beside), each at its
    own reproduce_at; none unless the artefact is made at its own (the default scale)."""
    if SCALE != REPRODUCTION:
        return []
    return [f for other in PLAN.sweeps[artefact].beside for f in cell_files(other)]


def _planned_states():
    """Every run of every sweep at the scale it is planned at, with its state."""
    states, family = {}, {}
    for artefact in PLAN.sweeps:
        scale = artefact_scale(artefact)
        for cell in PLAN.cells(scale, artefact_seeds(artefact, scale), [artefact]):
            s = cell_state(scale, cell)
            states[s.folder] = s
            family[s.folder] = env_info(cell.env)[0]
    return list(states.values()), family


# Why cached runs are planned again: one line per cause, whenever any cached run is stale.
_stale = stale_lines(*_planned_states())
if _stale:
    print(f"mpac: cached runs planned again, by cause (mpac/identity.py):", file=sys.stderr)
    for _line in _stale:
        print(f"  {_line}", file=sys.stderr)


def env_mem_mb(wildcards):
    """Memory by env kind (classic control or ALE); profiles/slurm may raise it per rule."""
    return MEM_MB[env_info(wildcards.env)[0]]


def env_disk_mb(wildcards):
    """Disk by env kind (classic control or ALE), not Snakemake's default of 50 GB a job."""
    return DISK_MB[env_info(wildcards.env)[0]]


def train_demos(wildcards):
    """A run's inputs: none once it is current, and its demonstrations' marker while it is to do.

    A finished run does not depend on its demonstration file (which is not committed): Snakemake
    plans the producer of any missing input, so a fresh clone would otherwise plan the expert and
    the demonstrations again, and with them every run that used them. It refuses an identity that
    is not this checkout's (a marker asked for by hand)."""
    cell = cell_of(wildcards.scale, wildcards.env, wildcards.variant, wildcards.seed)
    want = EXPECTED.run(wildcards.scale, cell)["identity"]
    if wildcards.identity.partition(".")[0] != want:
        sys.exit(f"{run_dir(wildcards)}: identity {wildcards.identity} is not this checkout's "
                 f"({want}); ask for a target, not for a marker")  # fmt: skip
    if not cell.variant.needs_demos or cell_state(wildcards.scale, cell).cause is None:
        return []
    return [demos_marker(wildcards.scale, wildcards.env)]


def demos_marker(scale, env):
    """The marker an env's demonstrations are asked for by (their file is not committed)."""
    folder = str(Path(layout.demos_file(RESULTS, scale, env)).parent)
    expected = EXPECTED.demos(scale, env)
    made = Path(folder, "demos.npz")
    problem = None if made.exists() else "demos.npz is missing"
    return f"{folder}/{state(folder, expected, problem).marker}"


def expert_marker(scale, env):
    """The marker an env's expert is asked for by; without its policy.pt (not committed) it is
    trained again."""
    folder = layout.expert_dir(RESULTS, scale, env)
    expected = EXPECTED.expert(scale, env)
    problem = None if Path(folder, "policy.pt").exists() else "policy.pt is missing"
    return f"{folder}/{state(folder, expected, problem).marker}"


def stage_reads(entry):
    """mpac.plan.stage's --reads: the identity of each file the product reads."""

    def reads(wildcards):
        if entry == "run":
            cell = cell_of(wildcards.scale, wildcards.env, wildcards.variant, wildcards.seed)
            pairs = EXPECTED.run_reads(wildcards.scale, cell)
        else:  # demos
            pairs = {"policy": EXPECTED.expert(wildcards.scale, wildcards.env)["identity"]}
        return " ".join(f"--reads {k}={v}" for k, v in pairs.items())

    return reads


def staging_dir(wildcards):
    return layout.staging_dir(run_dir(wildcards))


def train_args(wildcards):
    """mpac.train overrides that determine the result: the params that trigger a rerun."""
    variant = PLAN.variant(wildcards.variant)
    cell = Cell(wildcards.env, variant, int(wildcards.seed))
    demos = None
    if variant.needs_demos:
        demos = layout.demos_file(RESULTS, wildcards.scale, wildcards.env)
    budget = PLAN.budget(wildcards.env, wildcards.scale)
    return shlex.join(train_overrides(cell, wildcards.scale, budget, demos))


def train_runtime(wildcards):
    variant = PLAN.variant(wildcards.variant)
    budget = PLAN.budget(wildcards.env, wildcards.scale)
    return runtime_minutes(run_seconds(wildcards.env, budget, variant.preferences))


def expert_args(wildcards):
    return shlex.join(expert_overrides(PLAN.demo_sources[wildcards.env], wildcards.scale))


def expert_runtime(wildcards):
    source = PLAN.demo_sources[wildcards.env]
    return runtime_minutes(run_seconds(wildcards.env, source.expert_budgets[wildcards.scale]))


def demo_args(wildcards):
    return shlex.join(demos_overrides(PLAN.demo_sources[wildcards.env], wildcards.scale))


def demo_identity_args(wildcards):
    """What mpac.demos composes, for the demonstrations' identity (mpac.plan.current)."""
    return shlex.join(demos_recorded(PLAN.demo_sources[wildcards.env], wildcards.scale))


def digest(paths):
    """A short hash of the files' contents: a params value that changes when they do."""
    h = hashlib.sha256()
    for path in paths:
        h.update(Path(path).read_bytes())
    return h.hexdigest()[:16]


def results_dir(wildcards):
    """The results folder the runs are read from: config["results"], as a function, since the
    report rules run where the runs are (localrule) and are not to pass for a file prefix."""
    return RESULTS


def made_stamp(artefact, name=None):
    """An empty output of an artefact's rule, named by the markers of the runs it reads.

    Snakemake looks for the inputs' producers only of a job that must run, and a table that
    exists has no other reason to (mtimes are no trigger: a fresh clone's are arbitrary), so a
    stale run under an existing table would never be trained. A run gone stale is asked for under
    a new marker; that changes this name, and the rule's missing output makes it run, and its
    missing input the run's training. Under logs/, not committed."""
    names = "\n".join(f.removeprefix(str(RESULTS)) for f in cell_files(artefact))  # any results=
    digest = hashlib.sha256(names.encode()).hexdigest()[:12]
    return f"{RESULTS}/{artefact_scale(artefact)}/logs/made/{name or artefact}.{digest}"


def artefact_targets(artefact):
    """What asking for an artefact asks for: its files and its stamp (made_stamp)."""
    return [*artefact_files(artefact), made_stamp(artefact)]


def artefact_files(artefact):
    if artefact in TABLES:
        return table_files(artefact)
    return study_files(artefact) if artefact in STUDIES else figure_files(artefact)


def table_files(artefact="table1"):
    scale = artefact_scale(artefact)
    return [f"{RESULTS}/{scale}/tables/{artefact}.{ext}" for ext in ("md", "tex", "csv", "html")]


def study_files(artefact):
    """The robustness table: .md (the report's section), .csv, .json (every number), .png (its
    grid, for the HTML report)."""
    scale = artefact_scale(artefact)
    return [f"{RESULTS}/{scale}/tables/{artefact}.{ext}" for ext in ("md", "csv", "json", "png")]


def study_digest(artefact):
    """What the robustness table reads beyond its own runs: the run files of the baselines'
    sweeps that are there (a param, so that a changed or a new baseline run remakes it; not an
    input, so that `robustness` plans no baseline training). Which sweeps those are is cached
    (mpac.report.studied): the claims that decide it import torch and scipy."""

    def made_from(wildcards):
        scale = artefact_scale(artefact)  # mpac.report reads the baselines at the study's scale
        read = [a for a in studied_artefacts() if a in PLAN.sweeps]
        files = [f"{layout.run_dir(RESULTS, scale, c.env, c.variant.id, c.seed)}/{name}"
                 for c in PLAN.cells(scale, None, read) for name in layout.RUN_FILES]  # fmt: skip
        present = [f for f in files if Path(f).exists()]
        return digest(present) + f"-{len(present)}"

    return made_from


def figure_files(artefact):
    scale = artefact_scale(artefact)
    return [f"{RESULTS}/{scale}/figures/{artefact}.{ext}" for ext in ("pdf", "png")]


def report_params(artefact):
    """What an artefact is made from, beyond its input files: the params that trigger a remake."""
    sweep = PLAN.sweeps[artefact]
    scale = artefact_scale(artefact)
    seeds = artefact_seeds(artefact, scale)
    params = {"seeds": ",".join(map(str, seeds)), "budget": sweep.budgets[scale], "scale": scale}
    if artefact in STUDIES:
        params["made_from"] = study_digest(artefact)
    return params


def made_message(artefact, made=None):
    """The console's line for the job that makes ``made`` (the artefact's table or figure by
    default) from the artefact's runs: what it writes and where, from how many runs."""
    scale = artefact_scale(artefact)
    runs = len(PLAN.cells(scale, artefact_seeds(artefact, scale), [artefact]))
    sweep = str(PLAN.sweeps[artefact].path).replace("{", "{{").replace("}", "}}")
    files = ale_aggregate_files() if made else artefact_files(artefact)  # not its stamp
    written = " ".join(files).replace("{", "{{").replace("}", "}}")
    return f"{made or artefact}: {written} from the {runs} run{'s' * (runs != 1)} of {sweep}"
