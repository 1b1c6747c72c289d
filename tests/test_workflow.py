"""The Snakemake workflow: what a dry run plans, the cache, the sweeps, lint, and (slow) smoke.

Dry runs write their results folder to ``tmp_path`` (``--config results=...``), so committed
results never change what a test expects. The end-to-end smoke run is opt-in (it trains 126
jobs: minutes on 2 idle cores) and meant as a CI step of its own:
``MPAC_SMOKE_E2E=1 python -m pytest -q -m slow tests/test_workflow.py``; with
``MPAC_SMOKE_KEEP_RESULTS=<dir>`` it leaves its results there (no checkpoints), the local
reference of CI's cluster step (``.ci/cluster``).
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml

from mpac.plan.sweeps import FIGURE_KINDS, SCALES, SweepError, load_sweeps, parse_seeds
from tests.test_aggregate import write_run

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
ATARI = ["ms_pacman", "beam_rider", "breakout", "pong", "seaquest", "space_invaders", "qbert"]
TRAIN_RULES = ("train", "expert", "demos")
WILDCARDS = re.compile(r"wildcards: scale=(\w+), env=(\w+), variant=([\w-]+), seed=(\d+)")


def snakemake(
    *args: str, cwd: Path = ROOT, check: bool = True, env: dict | None = None
) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", **(env or {}))
    out = subprocess.run([*SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, env=env)
    if check:
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out


def config_args(results: Path, **config: object) -> list[str]:
    pairs = [f"{k}={v}" for k, v in {"results": results, **config}.items()]
    return ["--config", *pairs]


def plan(
    targets: list[str], results: Path, cwd: Path = ROOT, **config: object
) -> tuple[Counter, set[tuple]]:
    """Jobs per rule, and the (scale, env, variant, seed) of every planned training run."""
    out = snakemake("-n", *config_args(results, **config), "--", *targets, cwd=cwd)
    text = out.stdout + out.stderr
    counts: Counter = Counter()
    block = re.search(r"Job stats:\n(.*?)\ntotal", text, re.S)
    if block:
        for line in block.group(1).splitlines()[2:]:
            rule, count = line.split()
            counts[rule] = int(count)
    else:
        assert "Nothing to be done" in text, text[-2000:]
    cells = {(s, e, v, int(seed)) for s, e, v, seed in WILDCARDS.findall(text)}
    return counts, cells


def expected_cells(artefacts: list[str], scale: str, seeds=None) -> set[tuple]:
    sweeps = load_sweeps(ROOT / "sweeps")
    return {(scale, c.env, c.variant.id, c.seed) for c in sweeps.cells(scale, seeds, artefacts)}


def training(counts: Counter) -> dict[str, int]:
    return {rule: counts[rule] for rule in TRAIN_RULES if counts[rule]}


# -- what a target plans -------------------------------------------------------------------------


def test_table1_at_paper_scale_plans_7_games_x_2_variants_x_10_seeds(tmp_path):
    counts, cells = plan(["table1"], tmp_path, scale="paper")
    assert training(counts) == {"train": 7 * 2 * 10}
    assert cells == {("paper", g, v, s) for g in ATARI for v in ("a2c", "mpac") for s in range(10)}
    assert counts["table1"] == 1


@pytest.mark.parametrize(
    ("target", "jobs"),
    [
        ("fig1a", {"train": 6 * 10, "expert": 1, "demos": 1}),
        ("fig1b", {"train": 4 * 10}),
        ("fig2", {"train": 10, "expert": 1, "demos": 1}),
        ("fig3", {"train": 2 * 10, "expert": 1, "demos": 1}),
        ("fig4", {"train": 7 * 2 * 10}),
    ],
)
def test_each_figure_plans_exactly_its_cells_for_seeds_0_to_9(tmp_path, target, jobs):
    counts, cells = plan([target], tmp_path, scale="paper")
    assert training(counts) == jobs
    assert cells == expected_cells([target], "paper")
    assert {seed for *_, seed in cells} == set(range(10))
    assert counts[target] == 1


def test_all_runs_a_cell_shared_by_two_artefacts_once(tmp_path):
    counts, cells = plan(["all"], tmp_path, scale="paper")
    # pendulum: 6 (Fig. 1a) + 4 (Fig. 1b) - 1 shared (A2C) variants; Fig. 2 reuses Fig. 1a's
    # acrobot: Fig. 1b's 4 variants (the appendix's reading)
    # ALE: 7 x 2 (Table 1 = Fig. 4) + 1 (Fig. 3's demonstration variant on Ms. Pac-Man)
    # The peer checks add SB3 A2C only (their A2C is the runs above): 10 pendulum, 2 games x 5.
    # Acrobot: Fig. 1b's 4 variants. The robustness study: 39 variants x seeds 0-4 on pendulum;
    # GAIL at fixed weights: 5 variants x seeds 0-4; GAIL capped: 3 variants x seeds 0-4.
    assert training(counts) == {"train": 535, "expert": 2, "demos": 2}
    assert len(cells) == 535
    by_env = Counter(env for _, env, *_ in cells)
    assert by_env["pendulum"] == 9 * 10 + 10 + 39 * 5 + 5 * 5 + 3 * 5
    assert by_env["acrobot"] == 4 * 10
    assert sum(by_env.values()) - by_env["pendulum"] - by_env["acrobot"] == 160


def test_robustness_plans_only_the_runs_of_its_readings(tmp_path):
    """`snakemake robustness` trains its 195 runs (and the demonstrations they need), none of
    the baselines' it reads: those are other artefacts' (and the report's) to plan."""
    counts, cells = plan(["robustness"], tmp_path)  # the default scale: its reproduce_at, paper
    assert training(counts) == {"train": 39 * 5, "expert": 1, "demos": 1}
    assert cells == expected_cells(["robustness"], "paper")
    sweeps = load_sweeps(ROOT / "sweeps").sweeps
    baselines = {v.id for name, s in sweeps.items() if name != "robustness" for v in s.variants}
    assert not {variant for _, _, variant, _ in cells} & baselines
    assert counts["robustness"] == 1
    # its readings are set against the baseline on its own seeds: --config seeds beyond them
    # does not apply to it (mpac.report would refuse them after training), fewer do
    assert plan(["robustness"], tmp_path, seeds="0-9")[1] == cells
    fewer = plan(["robustness"], tmp_path, seeds="0-2")[1]
    assert fewer == {c for c in cells if c[3] <= 2}


def test_default_scale_makes_each_artefact_at_its_reproduce_at(tmp_path):
    """`reproduction`, the default: classic control at the paper's budget, ALE at the small one
    but for the ALE peer check, at medium."""
    counts, cells = plan(["all"], tmp_path)
    by_env = {(env, scale) for scale, env, *_ in cells}
    assert {scale for env, scale in by_env if env in ("pendulum", "acrobot")} == {"paper"}
    assert {scale for env, scale in by_env if env in ATARI} == {"small", "medium"}
    medium = {(e, v, s) for scale, e, v, s in cells if scale == "medium"}
    peer = {
        (e, v, s) for e in ("seaquest", "ms_pacman") for v in ("a2c", "sb3-a2c") for s in range(5)
    }
    assert medium == peer
    # 100 Pendulum + 40 Acrobot at paper; 150 ALE at small (Table 1 = Fig. 4, Fig. 3's); 20 peer;
    # the robustness study's 195 Pendulum runs at paper, GAIL at fixed weights' 25, capped's 15
    assert training(counts) == {"train": 310 + 195 + 25 + 15, "expert": 2, "demos": 2}
    out = snakemake("-n", *config_args(tmp_path), "--", "report", check=False)
    assert out.returncode == 1 and "rule train" not in out.stdout + out.stderr  # it only reads
    assert "report: 545 runs are missing" in error_line(out)


def test_the_ale_peer_check_is_planned_at_medium_on_table_1s_a2c_runs(tmp_path):
    """Seaquest and Ms. Pac-Man, 5 seeds; its A2C is Table 1's cells at medium, so
    only the SB3 runs are its own; the cost model prices exactly those 20 runs."""
    from mpac.plan.cost import plan_seconds, run_seconds

    counts, cells = plan(["peer_atari"], tmp_path)
    games = ("seaquest", "ms_pacman")
    assert cells == {
        ("medium", g, v, s) for g in games for v in ("a2c", "sb3-a2c") for s in range(5)
    }
    assert training(counts) == {"train": 20} and counts["peer_atari"] == 1
    both = plan(["peer_atari", "table1"], tmp_path, scale="medium")[1]
    assert len(both) == 140 + 10  # Table 1 at medium holds the peer check's A2C runs
    sweeps = load_sweeps(ROOT / "sweeps")
    cost = plan_seconds(sweeps, "medium", artefacts=["peer_atari"])
    assert cost["experts"] == cost["demos"] == 0
    peer = sweeps.cells("medium", None, ["peer_atari"])
    expected = sum(run_seconds(c.env, sweeps.budget(c.env, "medium")) for c in peer)
    assert cost["runs"] == pytest.approx(expected)


def test_the_measured_costs_time_finished_runs_and_count_the_rest(tmp_path, capsys):
    """`python -m mpac.plan.cost --measured`: the wall times of finished runs beside the model,
    a resumed run (its stretches, perhaps on other machines) and a missing one counted apart."""
    import json

    from mpac.plan.cost import main, run_seconds

    sweeps = load_sweeps(ROOT / "sweeps")
    cells = sweeps.cells("medium", None, ["peer_atari"])
    seaquest = [c for c in cells if (c.env, c.variant.id) == ("seaquest", "a2c")]
    for minutes, cell in zip((20, 30, 40, 99), seaquest[:4], strict=True):
        cell.run_dir(tmp_path, "medium").mkdir(parents=True)
        summary = {"wall_s": 60.0 * minutes, "resumed": minutes == 99, "threads": 1}
        (cell.run_dir(tmp_path, "medium") / "summary.json").write_text(json.dumps(summary))
    assert main(["--scale", "medium", "--artefact", "peer_atari", "--measured", str(tmp_path)]) == 0
    rows = {
        cols[1].strip(): [c.strip() for c in cols[2:-1]]
        for cols in (line.split("|") for line in capsys.readouterr().out.splitlines())
        if len(cols) > 8
    }
    timed, median, estimate, ratio, hours, resumed, missing = rows["seaquest / a2c"]
    expected = run_seconds("seaquest", sweeps.budget("seaquest", "medium")) / 60
    assert (int(timed), float(median), int(resumed), int(missing)) == (3, 30.0, 1, 1)
    assert float(estimate) == pytest.approx(expected, abs=0.05)
    assert float(ratio) == pytest.approx(30.0 / expected, abs=0.01)
    assert float(hours) == pytest.approx(1.5)
    assert rows["ms_pacman / a2c"][0] == "0"  # nothing finished: nothing timed
    with pytest.raises(SystemExit) as exit_:
        main(["--measured", str(tmp_path / "nowhere")])
    assert exit_.value.code == 2


def test_seeds_narrow_and_scales_have_their_own_defaults(tmp_path):
    assert training(plan(["table1"], tmp_path, scale="paper", seeds="0-4")[0]) == {"train": 70}
    counts, cells = plan(["fig1b"], tmp_path, scale="small", seeds="[3,7]")
    assert {seed for *_, seed in cells} == {3, 7} and training(counts) == {"train": 8}
    counts, cells = plan(["table1"], tmp_path)  # default scale: small, seeds 0-9
    assert {s for s, *_ in cells} == {"small"} and training(counts) == {"train": 140}
    counts, cells = plan(["table1"], tmp_path, scale="smoke")  # smoke: seeds 0-2
    assert training(counts) == {"train": 7 * 2 * 3}


def test_shell_commands_follow_the_training_and_demonstration_contracts(tmp_path):
    out = snakemake("-n", "-p", *config_args(tmp_path, scale="paper"), "--", "fig2")
    text = out.stdout + out.stderr
    base = f"{tmp_path}/paper"
    assert (
        "python -m mpac.expert env=pendulum seed=999999 scale=paper budget.epochs=300 "
        "budget.steps_per_epoch=1000"
    ) in text
    assert f"run_dir={base}/experts/pendulum.staging threads=1" in text
    assert (
        f"python -m mpac.demos policy={base}/experts/pendulum/policy.pt env=pendulum seed=999999 "
        f"transitions=10000 out={base}/demos/pendulum/demos.npz"
    ) in text
    run = (
        f"python -m mpac.train env=pendulum algo=mpac "
        f"'preferences=[entropy,conserve,reference,gail]' seed=7 scale=paper budget.epochs=100 "
        f"budget.steps_per_epoch=1000 budget.eval_episodes=10 budget.eval_max_steps=1000 "
        f"demos={base}/demos/pendulum/demos.npz "
        f"run_dir={base}/runs/pendulum/mpac-all/seed7.staging threads=1"
    )
    assert run in text
    # the staging folders are the workflow's: what another config left there is replaced
    assert text.count("progress=log --overwrite >") == 11  # 10 runs and the expert
    # trained into a staging folder, then moved into place with the marker of its identity,
    # which the job computes again from its overrides and the identity of its demonstrations
    from mpac.plan.current import Expected
    from mpac.plan.sweeps import Cell

    plan_ = load_sweeps(ROOT / "sweeps")
    expected = Expected(plan_, tmp_path)
    cell = Cell("pendulum", plan_.variant("mpac-all"), 7)
    identity, demos = expected.run("paper", cell)["identity"], expected.demos("paper", "pendulum")
    run_dir = f"{base}/runs/pendulum/mpac-all/seed7"
    assert (
        f"python -m mpac.plan.stage {run_dir}.staging {run_dir} identity-{identity}.json run "
        f"--reads demos={demos['identity']} -- env=pendulum algo=mpac"
    ) in text


def test_table1_at_medium_scale_is_planned_at_1m_agent_steps(tmp_path):
    counts, cells = plan(["table1"], tmp_path, scale="medium")
    assert training(counts) == {"train": 7 * 2 * 10}
    assert cells == {("medium", g, v, s) for g in ATARI for v in ("a2c", "mpac") for s in range(10)}
    out = snakemake("-n", "-p", *config_args(tmp_path, scale="medium"), "--", "table1")
    budget = "budget.epochs=100 budget.steps_per_epoch=625 budget.eval_episodes=5"
    commands = [line for line in out.stdout.splitlines() if "python -m mpac.train" in line]
    assert len(commands) == 140 and all(budget in line for line in commands)


@pytest.mark.parametrize(
    "logger, passed",
    [
        (None, "'logger=[csv]'"),
        ("tensorboard", "'logger=[csv,tensorboard]'"),
        ("[tensorboard,wandb]", "'logger=[csv,tensorboard,wandb]'"),
        ("[csv,wandb]", "'logger=[csv,wandb]'"),
    ],
)
def test_the_logger_is_passed_to_every_training_job(tmp_path, logger, passed):
    config = {"scale": "smoke"} if logger is None else {"scale": "smoke", "logger": logger}
    out = snakemake("-n", "-p", *config_args(tmp_path, **config), "--", "peer_pendulum")
    commands = [line for line in out.stdout.splitlines() if "python -m mpac.train" in line]
    assert len(commands) == 2 * 3 and all(passed in line for line in commands), commands


def test_the_logger_is_not_part_of_a_runs_identity(tmp_path):
    """A run the workflow made (so with Snakemake's metadata) is not redone for another logger."""
    from mpac.plan.current import Expected
    from mpac.plan.sweeps import Cell

    work = working_tree_copy(tmp_path / "work")
    plan_ = load_sweeps(work / "sweeps")
    identity = Expected(plan_, "results").run("smoke", Cell("pendulum", plan_.variant("a2c"), 0))
    target = f"results/smoke/runs/pendulum/a2c/seed0/identity-{identity['identity']}.json"
    snakemake("--cores", "1", target, "--config", "scale=smoke", cwd=work)
    for logger in ("tensorboard", "[tensorboard,wandb]"):
        out = snakemake("-n", target, "--config", "scale=smoke", f"logger={logger}", cwd=work)
        assert "Nothing to be done" in out.stdout + out.stderr, out.stdout[-2000:]


def test_a_bad_config_is_refused_before_planning(tmp_path):
    for key, value in [("scale", "huge"), ("seeds", "nine"), ("logger", "mlflow")]:
        out = snakemake("-n", *config_args(tmp_path, **{key: value}), "--", "table1", check=False)
        line = error_line(out)
        assert out.returncode == 2 and line.startswith(f"--config {key}={value}:"), line


def test_slurm_profile_gives_each_rule_its_resources(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    out = snakemake(
        "-n", "-p", "--workflow-profile", "profiles/slurm",
        *config_args(tmp_path, scale="paper"),
        "--", "fig3",
        env={"SLURM_ACCOUNT": "acct", "SLURM_PARTITION": "part"},
    )  # fmt: skip
    jobs = re.findall(r"rule (\w+):\n(.*?)(?=\n\[|\Z)", out.stdout + out.stderr, re.S)
    resources = {rule: body for rule, body in jobs}
    atari = resources["train"]  # fig3 trains Ms. Pac-Man only
    # the threads the job gets, without --cores; memory and disk from measured needs
    assert "mem_mb=2000" in atari and "slurm_account=acct" in atari and " threads=2 " in atari
    assert "disk_mb=500," in atari and "disk_mb=50000" not in out.stdout + out.stderr
    assert "slurm_partition=part" in resources["expert"]
    runtime = int(re.search(r"runtime=(\d+)", atari).group(1))
    assert runtime > 8 * 60  # 10M agent steps on one core take hours, and the request says so


def test_lint_is_clean():
    out = snakemake("--lint")
    assert "Congratulations, your workflow is in a good condition" in out.stdout + out.stderr


@pytest.mark.parametrize("target", ["table1", "all"])  # all holds the robustness study
def test_planning_leaves_the_figure_and_statistics_libraries_unloaded(target):
    """Every snakemake call parses the workflow (each job of a cluster run too): it loads what
    planning needs, not the report's plotting and statistics stacks nor, once this code's
    registry and variant checks are cached, torch and Hydra: seconds of each parse."""
    snakemake("-n", target, "--quiet")  # the first plan of this code caches them
    out = subprocess.run(
        [*SNAKEMAKE[:1], "-X", "importtime", *SNAKEMAKE[1:], "-n", target, "--quiet"],
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    loaded = {line.rsplit("|", 1)[-1].strip() for line in out.stderr.splitlines()
              if line.startswith("import time:")}  # fmt: skip
    assert "mpac.plan.check" in loaded  # the check reads the output it means to
    assert not {"matplotlib", "scipy", "rliable", "torch", "hydra"} & loaded


def test_the_registry_planning_reads_is_the_packages_cached_per_code_key(
    tmp_path, monkeypatch
):
    """Planning's registry equals the package's own names; the cached file answers a later plan
    of the same code without the package, other code reads the package again, and a broken file
    or a cache folder that cannot be made still plans."""
    from mpac import config, preferences, seeding
    from mpac.plan import registry as planned
    from mpac.plan.usercache import CACHE_DIR_VARIABLE

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path / "cache"))
    version = ["v0"]
    monkeypatch.setattr(planned, "code_key", lambda: version[0])
    reads: list[int] = []
    from_package = planned.Registry.from_package
    monkeypatch.setattr(planned.Registry, "from_package",
                        classmethod(lambda cls: reads.append(1) or from_package()))  # fmt: skip

    def lookup() -> planned.Registry:
        planned.registry.cache_clear()  # a new process
        return planned.registry()

    first = lookup()
    assert first.algos == tuple(config.ALGOS) and first.no_preferences == config.NO_PREFERENCES
    assert first.needs_demonstrations == {
        name: cls.needs_demonstrations for name, cls in preferences.REGISTRY.items()
    }
    assert first.max_seed == seeding.MAX_SEED and len(reads) == 1
    assert lookup() == first and len(reads) == 1  # the file answers
    version[0] = "v1"
    assert lookup() == first and len(reads) == 2  # other code: the package again
    cache = tmp_path / "cache" / planned.REGISTRY_FILE
    assert list(json.loads(cache.read_text())) == ["v0", "v1"]
    cache.write_text("{half written")
    assert lookup() == first and len(reads) == 3 and lookup() == first and len(reads) == 3
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path / "a file"))
    (tmp_path / "a file").write_text("")  # a cache folder that cannot be made
    assert lookup() == first and lookup() == first and len(reads) == 5
    planned.registry.cache_clear()


def test_the_sweeps_the_study_reads_are_the_reports_cached_per_report_version(
    tmp_path, monkeypatch
):
    """The robustness study's baselines, as the report's readings say (a param of its rule):
    a later plan of the same code reads the cached list, a change to mpac/report/ reads again."""
    from mpac.plan.usercache import CACHE_DIR_VARIABLE
    from mpac.report import studied, study

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path / "cache"))
    asked: list[int] = []
    reference = study.studied_artefacts
    monkeypatch.setattr(study, "studied_artefacts", lambda: asked.append(1) or reference())
    report_version = studied._report_version
    version = ["r0"]
    monkeypatch.setattr(studied, "_report_version", lambda: version[0])

    def lookup() -> list[str]:
        studied.studied_artefacts.cache_clear()  # a new process
        return studied.studied_artefacts()

    assert lookup() == reference() == ["fig1a", "fig1b", "fig1b_acrobot", "fig2"]
    assert lookup() == reference() and len(asked) == 1  # the file answers
    version[0] = "r1"
    assert lookup() == reference() and len(asked) == 2
    studied.studied_artefacts.cache_clear()
    report = tmp_path / "report"  # the version follows every file of mpac/report/
    shutil.copytree(studied.REPORT, report, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(studied, "REPORT", report)
    first = report_version()
    assert report_version() == first
    (report / "study.py").write_text((report / "study.py").read_text() + "# edited\n")
    assert report_version() != first


def test_variant_checks_are_shared_by_checkouts_and_keyed_by_the_code(tmp_path, monkeypatch):
    """A second checkout of the same code composes nothing; other numerics or other check rules
    compose again; the file keeps the most recent versions only, and a broken one is remade."""
    from mpac.plan import check, usercache

    whole = load_sweeps(ROOT / "sweeps")
    plan_ = whole.without({name: "left out" for name in whole.sweeps if name != "fig1b"})
    composed: list[list[str]] = []
    monkeypatch.setattr(
        check, "_compose", lambda o: composed.append(o) or {"error": None, "warnings": []}
    )
    version = ["v0"]
    monkeypatch.setattr(check, "code_key", lambda: version[0])
    cache = tmp_path / "cache" / "variant-checks.json"

    def checked() -> int:
        before = len(composed)
        assert check.check_variants(plan_, lambda name: "paper", cache) == ({}, {})
        return len(composed) - before

    first = checked()
    assert first == len({tuple(o) for o in composed}) > 0  # each variant on each env, once
    assert checked() == 0  # another checkout, the same code: the same file answers
    later = [f"v{i}" for i in range(1, usercache.KEPT_VERSIONS + 1)]
    for newer in later:
        version[0] = newer
        assert checked() == first
    assert list(json.loads(cache.read_text())) == later  # v0 dropped, the most recent last
    monkeypatch.setattr(check, "_SOURCE", "other rules")
    assert checked() == first
    cache.write_text("{half written")
    assert checked() == first and json.loads(cache.read_text())
    cache = tmp_path / "a file" / "variant-checks.json"
    cache.parent.write_text("")  # a cache folder that cannot be made: it plans all the same
    assert checked() == first and checked() == first
    monkeypatch.setenv(usercache.CACHE_DIR_VARIABLE, str(tmp_path / "elsewhere"))
    assert check.variant_checks_file() == tmp_path / "elsewhere" / "variant-checks.json"


# -- the cache -----------------------------------------------------------------------------------


def mark_current(run: Path, sweeps: Path = ROOT / "sweeps") -> dict:
    """Give a run folder (``<results>/<scale>/runs/<env>/<variant>/seed<s>``) the marker of the
    identity this checkout expects of it, as mpac.plan.stage leaves it; returns its manifest."""
    from mpac.plan.current import Expected
    from mpac.plan.stage import write_marker
    from mpac.plan.sweeps import Cell

    results, (scale, _, env, variant, seed) = run.parents[4], run.parts[-5:]
    plan_ = load_sweeps(sweeps, user=True)
    cell = Cell(env, plan_.variant(variant), int(seed.removeprefix("seed")))
    expected = Expected(plan_, results).run(scale, cell)
    from mpac.runio import file_digests, file_sha256

    summary = json.loads((run / "summary.json").read_text())
    digests = file_digests(run, ("metrics.csv", "config.yaml"))
    (run / "summary.json").write_text(json.dumps({**summary, "files": digests}))
    files = {"summary.json": file_sha256(run / "summary.json")}
    write_marker(run, f"identity-{expected['identity']}.json", expected, files)
    return expected


def fill_cache(results: Path, scale: str = "smoke") -> None:
    """Every cell of every artefact, as finished runs with mtimes older than anything else."""
    sweeps = load_sweeps(ROOT / "sweeps")
    old = time.time() - 10 * 365 * 86400
    for cell in sweeps.cells(scale):
        run = write_run(results, sweeps, cell.env, cell.variant.id, cell.seed)
        mark_current(run)
        for f in run.iterdir():
            os.utime(f, (old, old))


def test_a_complete_cache_plans_no_training_and_a_gap_plans_only_the_gap(tmp_path):
    results = tmp_path / "results"
    fill_cache(results)
    counts, _ = plan(["all"], results, scale="smoke")
    assert training(counts) == {}  # no run, no expert, no demonstrations: they are not there
    assert counts["table1"] == 1 and counts["fig4"] == 1
    shutil.rmtree(results / "smoke" / "runs" / "pendulum" / "mpac-all" / "seed1")
    counts, cells = plan(["all"], results, scale="smoke")
    assert training(counts) == {"train": 1, "expert": 1, "demos": 1}
    assert cells == {("smoke", "pendulum", "mpac-all", 1)}
    counts, _ = plan(["table1"], results, scale="smoke")
    assert training(counts) == {}


GIT = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "init.defaultBranch=main"]


def commit_all(repo: Path, message: str) -> None:
    subprocess.run([*GIT, "add", "."], cwd=repo, check=True)
    subprocess.run([*GIT, "commit", "-q", "-m", message], cwd=repo, check=True)


def test_a_fresh_clone_with_committed_runs_plans_no_training(tmp_path):
    """Runs committed with the repository's own .gitignore; a clone has new mtimes, no metadata."""
    origin = tmp_path / "origin"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(origin)], check=True)
    fill_cache(origin / "results")
    for run in (origin / "results" / "smoke" / "runs").glob("*/*/seed*"):
        (run / "policy.pt").write_bytes(b"checkpoint")  # as training leaves it; never committed
    commit_all(origin, "cache")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(origin), str(clone)], check=True)
    assert not list(clone.glob("results/**/*.pt"))
    for sweep in (clone / "sweeps").glob("*.yaml"):
        sweep.touch()  # sweeps newer than every run: mtimes must not matter
    out = snakemake("-n", "all", "--config", "scale=smoke", cwd=clone)
    text = out.stdout + out.stderr
    assert not [rule for rule in TRAIN_RULES if f"rule {rule}:" in text], text[-3000:]
    # each artefact's job says what it makes and from how many runs, not the files it reads
    assert made(text, "table1", 42) and made(text, "fig1a", 18), text[-3000:]
    assert max(line.count("/runs/") for line in text.splitlines()) <= 1


def made(text: str, artefact: str, runs: int | None = None) -> bool:
    """Whether a plan's console says it makes ``artefact``'s files (from ``runs`` runs): the
    rule's message (common.smk: made_message)."""
    made = rf"Job \d+: {artefact}: \S+/{artefact}\.\w+ .*"
    count = r"\d+" if runs is None else str(runs)
    line = rf"{made}from the {count} runs? of \S+{artefact}\.yaml"
    return re.search(line, text) is not None


def test_a_runs_identity_decides_what_a_clone_retrains(tmp_path):
    """Runs of their current identity are done. An edit to the report, docs, tests, or a comment
    in the training code plans none again; an edit that can move the numbers of ALE runs plans
    exactly those; one to our trainer every run of ours (experts and their demonstrations too),
    and each stale run's cause is one line."""
    work = working_tree_copy(tmp_path / "work")
    fill_cache(work / "results")
    counts, _ = plan(["all"], work / "results", scale="smoke", cwd=work)
    assert training(counts) == {} and counts["table1"] == 1
    for path in ("mpac/report/table.py", "docs/WORKFLOW.md", "tests/test_workflow.py",
                 "mpac/trainer.py", "mpac/networks.py", "mpac/envs/atari.py"):  # fmt: skip
        with open(work / path, "a") as f:
            f.write("\n# an edit that changes no number\n")
    counts, _ = plan(["all"], work / "results", scale="smoke", cwd=work)
    assert training(counts) == {}
    sweeps = load_sweeps(ROOT / "sweeps")
    with open(work / "mpac" / "envs" / "atari.py", "a") as f:
        f.write("\nNOOP_MAX = 30  # a new constant: the module's code is other code\n")
    out = snakemake("-n", *config_args(work / "results", scale="smoke"), "--", "all", cwd=work)
    counts, cells = plan(["all"], work / "results", scale="smoke", cwd=work)
    ale = {c for c in expected_cells(list(sweeps.sweeps), "smoke") if c[1] in ATARI}
    # and Ms. Pac-Man's expert and its demonstrations, which are ALE products too
    assert cells == ale and training(counts) == {"train": len(ale), "expert": 1, "demos": 1}
    assert f"  mpac/envs/atari.py changed: {len(ale)} runs (atari {len(ale)})" in out.stderr
    with open(work / "mpac" / "trainer.py", "a") as f:
        f.write("\nUNUSED = 1  # other code\n")
    counts, cells = plan(["all"], work / "results", scale="smoke", cwd=work)
    ours = {c for c in expected_cells(list(sweeps.sweeps), "smoke") if not c[2].startswith("sb3")}
    assert ours | ale == cells
    assert training(counts) == {"train": len(cells), "expert": 2, "demos": 2}


def test_a_rerun_that_fails_leaves_the_earlier_result_in_place(tmp_path):
    """The committed cells of a copy whose training now fails midway (after writing a partial
    metrics.csv): the jobs are planned (other code), run and fail; every file is as it was."""
    work = working_tree_copy(tmp_path / "work")
    plan_ = load_sweeps(ROOT / "sweeps")
    before = {}
    for cell in plan_.cells("smoke", [0], ["fig1b"]):
        run = write_run(work / "results", plan_, cell.env, cell.variant.id, cell.seed)
        mark_current(run)
        before.update({f: f.read_bytes() for f in run.iterdir()})
    (work / "mpac" / "train.py").write_text(
        "import sys\nfrom pathlib import Path\n\n"
        "for arg in sys.argv[1:]:\n"
        "    if arg.startswith('run_dir='):\n"
        "        Path(arg[8:]).mkdir(parents=True, exist_ok=True)\n"
        "        (Path(arg[8:]) / 'metrics.csv').write_text('partial\\n')\n"
        "sys.exit(1)\n"
    )
    out = snakemake(
        "--cores", "1", "fig1b", "--config", "scale=smoke", "seeds=0", cwd=work, check=False
    )
    assert out.returncode != 0 and "rule train:" in out.stdout + out.stderr
    after = {f: f.read_bytes() for f in before if f.exists()}
    assert after == before  # metrics.csv, summary.json, config.yaml and the old marker
    staged = list((work / "results" / "smoke" / "runs").glob("*/*/seed0.staging/metrics.csv"))
    assert len(staged) == 4  # the failed job's files stay in its staging folder


# -- workflow-level mistakes: each is one line ---------------------------------------------------


def error_line(out: subprocess.CompletedProcess) -> str:
    """The one line of a refused plan, less Snakemake's banner, its profile note and warnings."""
    lines = [line for line in (out.stdout + out.stderr).splitlines() if line.strip()]
    if "Building DAG of jobs..." in lines:
        lines = lines[lines.index("Building DAG of jobs...") + 1 :]
    noise = ("Using workflow specific profile", "Config file ", "warning: ")
    lines = [line for line in lines if not line.startswith(noise)]
    assert len(lines) == 1, lines
    return lines[0]


USER_SWEEP = {
    "artefact": "acrobot_eta",
    "title": "A2C against M-PAC with a small conserve eta",
    "kind": "curves",
    "envs": ["acrobot"],
    "variants": [
        {"id": "a2c", "algo": "a2c"},
        {
            "id": "mpac-conserve-eta005",
            "algo": "mpac",
            "preferences": ["entropy", "conserve"],
            "overrides": ["preferences.conserve.eta=0.05"],
        },
    ],
    "seeds": "0-1",
}


def user_sweep(change) -> dict:
    sweep = yaml.safe_load(yaml.safe_dump(USER_SWEEP))
    change(sweep)
    return sweep


def user_sweep_text(sweep: dict | str) -> str:
    """A user sweep's file: ``sweep`` as YAML; "BROKEN", it with a bracket left open (a typo);
    any other string, as it is."""
    if isinstance(sweep, dict):
        return yaml.safe_dump(sweep, sort_keys=False)
    if sweep == "BROKEN":
        return user_sweep_text(USER_SWEEP).replace("envs:\n- acrobot\n", "envs: [acrobot\n")
    return sweep


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    return working_tree_copy(tmp_path_factory.mktemp("mistakes") / "repo")


MISTAKES = [
    # (config, user sweep, target, exit status, what the line says)
    (["seeds=abc"], None, "table1", 2, "--config seeds=abc: expected an int, a list or a range"),
    (["scale=large"], None, "table1", 2, "--config scale=large: expected one of reproduction"),
    (["seed=3"], None, "table1", 2, "--config seed: unknown key"),
    (["threads=0"], None, "table1", 2, "--config threads=0: expected an integer >= 1"),
    (["device=gpu"], None, "table1", 2, "--config device=gpu: expected one of auto, cpu, cuda"),
    (
        [],
        user_sweep(lambda s: s["variants"][1].update(overrides=["preferences.conserv.eta=0.05"])),
        "acrobot_eta",
        2,
        "sweeps/user/acrobot_eta.yaml: variant mpac-conserve-eta005 on acrobot: Could not "
        "override 'preferences.conserv.eta'",
    ),
    (
        [],
        user_sweep(lambda s: s["variants"][0].update(algo="a2cc")),
        "acrobot_eta",
        2,
        "unknown algo 'a2cc'",
    ),
    ([], user_sweep(lambda s: s.update(envs=["acrobat"])), "user", 2, "unknown env 'acrobat'"),
    (
        [],
        user_sweep(lambda s: s["variants"][1].update(id="mpac")),
        "acrobot_eta",
        2,
        "variant 'mpac' is defined differently",
    ),
    # a YAML typo (no closing bracket): its targets refuse, naming the file and the line
    (
        [],
        "BROKEN",
        "acrobot_eta",
        2,
        "sweeps/user/acrobot_eta.yaml: not valid YAML: while "
        "parsing a flow sequence (line 4, column 7): expected ',' or ']'",
    ),
    ([], "BROKEN", "user", 2, "sweeps/user/acrobot_eta.yaml: not valid YAML"),
    ([], "", "acrobot_eta", 2, "sweeps/user/acrobot_eta.yaml: is empty"),
    (["results=README.md"], None, "table1", 2, "--config results=README.md: README.md is a file"),
    ([], None, "tabel1", 2, "target tabel1: no such target (targets: "),
    ([], None, "report", 1, "report: 545 runs are missing"),
    # three that once passed Snakemake's parse as a traceback, a schema dump or a planned job
    (["logger=mlflow"], None, "table1", 2, "--config logger=mlflow: expected one of csv,"),
    (["sweeps=nowhere"], None, "table1", 2, "--config sweeps=nowhere: no sweep files"),
    (["seeds=1000001"], None, "table1", 2, "--config seeds=1000001: seeds must be in 0..1000000"),
]

# Bad --config values as Snakemake's own parser reads them (`key=` is None, `[a,b]` a list of
# strings), each refused by the Snakefile's check in one line; the rows above run some of these
# through snakemake itself (exit 2, nothing written).
CONFIG_MISTAKES = [
    ("scale=large", "expected one of reproduction, smoke, small, medium, paper"),
    ("scale=SMALL", "did you mean small?"),
    ("scale=", "--config scale=: expected one of"),
    ("seeds=abc", "expected an int, a list or a range"),
    ("seeds=-1", "seeds must be in 0..1000000"),
    ("seeds=1000001", "seeds must be in 0..1000000"),
    ("seeds=9-0", "range '9-0' runs backwards"),
    ("seeds=1.5", "expected an int, a list or a range"),
    ("seeds=[]", "the selection is empty"),
    ("seeds=[3,x]", "--config seeds=[3,x]: expected an int, a list or a range"),
    ("seeds=0-10000000000", "seeds must be in 0..1000000"),  # refused before the range is built
    ("seeds=[0,[1]]", "--config seeds=[0,[1]]: "),  # parse_seeds takes it, the schema does not
    ("threads=0", "expected an integer >= 1"),
    ("threads=-2", "expected an integer >= 1"),
    ("threads=two", "expected an integer >= 1"),
    ("threads=1.5", "expected an integer >= 1"),
    ("threads=", "--config threads=: expected an integer >= 1"),
    ("device=gpu", "expected one of auto, cpu, cuda; did you mean cpu?"),
    ("device=CPU", "did you mean cpu?"),
    ("logger=mlflow", "expected one of csv, tensorboard, wandb, or a list of them"),
    ("logger=[csv,Tensorboard]", "did you mean tensorboard?"),
    ("logger=[csv,csv]", "a logger is named twice"),
    ("logger=[]", "expected one of csv, tensorboard, wandb"),
    ("logger=", "expected one of csv, tensorboard, wandb"),
    ("results=", "--config results=: expected a path"),
    ("sweeps=", "--config sweeps=: expected a path"),
    ("sweeps=nowhere", "no sweep files (*.yaml) there"),
    ("sweeps=[a,b]", "expected a string"),
    (f"results={ROOT / 'README.md'}", "README.md is a file, not a directory"),
    (f"results={ROOT / 'README.md' / 'runs'}", "README.md is a file, not a directory"),
    ("seed=3", "--config seed: unknown key"),
    ("Scale=small", "did you mean scale?"),
]


def config_check(entry: str) -> str | None:
    """What the Snakefile's check says of the default config with ``--config <entry>``."""
    from snakemake.cli import parse_config

    from mpac.plan.check import check_config

    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    config = yaml.safe_load((ROOT / "workflow/config/config.yaml").read_text())
    config["sweeps"] = str(ROOT / config["sweeps"])  # the Snakefile's folder, wherever pytest runs
    return check_config({**config, **parse_config([entry])}, schema)


@pytest.mark.parametrize(("entry", "message"), CONFIG_MISTAKES)
def test_each_bad_config_value_is_one_line(entry, message):
    line = config_check(entry)
    assert line is not None and "\n" not in line and message in line, line


@pytest.mark.parametrize("entry", ["seeds=0-9", "seeds=[3,7]", "logger=[csv,wandb]", "seeds="])
def test_a_good_config_value_passes_the_check(entry):
    assert config_check(entry) is None


def test_a_sweeps_folder_is_one_the_planner_can_load(tmp_path):
    """The check reads a folder as load_sweeps does: the demonstrations' file alone is no sweep,
    a user sweep alone is one."""
    (tmp_path / "demonstrations.yaml").write_text("{}")
    assert "no sweep files" in config_check(f"sweeps={tmp_path}")
    (tmp_path / "user").mkdir()
    shutil.copy(ROOT / "sweeps" / "fig1a.yaml", tmp_path / "user" / "mine.yaml")
    assert config_check(f"sweeps={tmp_path}") is None


@pytest.mark.parametrize(("config", "sweep", "target", "status", "message"), MISTAKES)
def test_each_workflow_mistake_is_one_line(repo, tmp_path, config, sweep, target, status, message):
    """Refused before anything is deleted or runs: an earlier run's files are as they were."""
    plan_ = load_sweeps(ROOT / "sweeps")
    run = write_run(tmp_path, plan_, "pendulum", "a2c", 0)
    before = {f: f.read_bytes() for f in run.iterdir()}
    user = repo / "sweeps" / "user"
    shutil.rmtree(user, ignore_errors=True)
    if sweep is not None:
        user.mkdir()
        (user / "acrobot_eta.yaml").write_text(user_sweep_text(sweep))
    args = ["-n", "--config", f"results={tmp_path}", *config, "--", target]
    out = snakemake(*args, cwd=repo, check=False)
    line = error_line(out)
    assert out.returncode == status and message in line, (out.returncode, line)
    assert {f: f.read_bytes() for f in run.iterdir()} == before
    if config == ["seed=3"]:
        assert line.endswith("did you mean seeds?")
    if target == "tabel1":
        assert line.endswith("; did you mean table1?")
    if sweep is not None:  # a broken user sweep breaks only its own targets
        plan(["table1"], tmp_path, cwd=repo, scale="smoke")


def test_a_broken_user_sweep_is_named_in_one_line_and_every_other_target_plans(repo, tmp_path):
    user = repo / "sweeps" / "user"
    shutil.rmtree(user, ignore_errors=True)
    args = ["-n", "--config", f"results={tmp_path}", "scale=smoke", "--", "table1"]
    clean = snakemake(*args, cwd=repo)
    user.mkdir()
    (user / "acrobot_eta.yaml").write_text(user_sweep_text("BROKEN"))
    broken = snakemake(*args, cwd=repo)
    named = [line for line in broken.stderr.splitlines() if "acrobot_eta" in line]
    assert named == [
        "warning: sweeps/user/acrobot_eta.yaml: not valid YAML: while parsing a flow sequence "
        "(line 4, column 7): expected ',' or ']', but got ':' (line 5, column 9); set aside: its "
        "targets refuse"
    ]

    def jobs(out: subprocess.CompletedProcess) -> str:
        return re.search(r"Job stats:\n.*?\ntotal +\d+", out.stdout + out.stderr, re.S).group(0)

    assert jobs(broken) == jobs(clean)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--forcerun", "table1", "table1"], "--forcerun took every word after it (table1 table1)"),
        (["table1", "--forcerun=tabel1"], "--forcerun tabel1: no such rule (rules: "),
        (["Table1"], "did you mean table1?"),
    ],
)
def test_a_target_misspelt_or_swallowed_is_one_line(repo, tmp_path, args, message):
    # the targets first: --config, too, takes every word after it
    out = snakemake("-n", *args, "--config", f"results={tmp_path}", cwd=repo, check=False)
    line = error_line(out)
    assert out.returncode == 2 and message in line, (out.returncode, line)


def test_the_command_line_is_read_as_snakemake_reads_it():
    """Targets after "--" count; a cluster's job plans nothing and is told nothing; Snakemake's
    API (no snakemake command line) is not read at all."""
    from mpac.plan.check import invocation

    asked = invocation(["/venv/lib/snakemake/__main__.py", "-n", "--config", "x=1", "--", "fig2"])
    assert asked.targets == ("fig2",) and not asked.job and not asked.lint
    job = ["snakemake", "--target-jobs", "train:scale=smoke,env=pendulum", "--mode", "remote"]
    assert invocation(job).job
    assert invocation(["snakemake", "--lint"]).lint
    assert invocation(["python", "-c", "..."]) is None


def test_the_readmes_forcerun_form_keeps_its_target():
    from mpac.plan.check import invocation

    asked = invocation(["snakemake", "--cores", "2", "--forcerun=report", "report"])
    assert asked.targets == ("report",) and asked.forcerun == ("report",) and not asked.swallowed
    readme = (ROOT / "README.md").read_text() + (ROOT / "docs" / "WORKFLOW.md").read_text()
    assert re.findall(r"--forcerun[ =]\S+", readme) and not re.findall(r"--forcerun \w", readme)


@pytest.mark.parametrize(
    ("target", "warned"),
    [("fig1a", []), ("table1", ["sweeps/table1.yaml"]),
     ("all", ["sweeps/fig1b_acrobot.yaml", "sweeps/fig4.yaml", "sweeps/robustness.yaml",
              "sweeps/table1.yaml"])],
)  # fmt: skip
def test_a_sweeps_standing_warning_is_said_only_when_it_is_planned(tmp_path, target, warned):
    out = snakemake("-n", *config_args(tmp_path), "--", target)
    said = {line.split(":")[1].strip() for line in out.stderr.splitlines()
            if line.startswith("warning: ") and "cannot bind" in line}  # fmt: skip
    assert sorted(said) == warned


def test_a_user_sweep_is_planned_apart_from_the_paper(repo, tmp_path):
    user = repo / "sweeps" / "user"
    shutil.rmtree(user, ignore_errors=True)
    user.mkdir()
    (user / "acrobot_eta.yaml").write_text(yaml.safe_dump(USER_SWEEP, sort_keys=False))
    out = snakemake(
        "-n", "-p", *config_args(tmp_path, scale="smoke"), "--", "acrobot_eta", cwd=repo
    )
    text = out.stdout + out.stderr
    assert f"{tmp_path}/smoke/figures/acrobot_eta.png" in text and "paper/" not in text
    assert "acrobot's 3 actions: the constraint cannot bind" in text  # entropy 2.0 > log 3
    counts, cells = plan(["all"], tmp_path, cwd=repo, scale="smoke")
    user_variant = USER_SWEEP["variants"][1]["id"]  # Fig. 1b on Acrobot is the paper's, in `all`
    assert "acrobot_eta" not in counts and not [c for c in cells if c[2] == user_variant]

    # its runs there, it builds its own figure, and nothing under paper/ changes
    from tests.test_reproduction import write_run as write_reproduction_run

    sweep = load_sweeps(repo / "sweeps", user=True).sweeps["acrobot_eta"]
    for cell in sweep.cells("smoke"):
        budget = sweep.budgets["smoke"]
        write_reproduction_run(tmp_path, "smoke", cell.env, cell.variant, cell.seed, budget)
        mark_current(Path(cell.run_dir(tmp_path, "smoke")), repo / "sweeps")
    paper = {f: f.read_bytes() for f in (repo / "paper").rglob("*") if f.is_file()}
    out = snakemake("--cores", "1", *config_args(tmp_path, scale="smoke"), "--", "acrobot_eta",
                    cwd=repo)  # fmt: skip
    assert "rule train" not in out.stdout + out.stderr
    assert (tmp_path / "smoke" / "figures" / "acrobot_eta.png").stat().st_size > 5000
    assert {f: f.read_bytes() for f in (repo / "paper").rglob("*") if f.is_file()} == paper


# -- the sweeps ----------------------------------------------------------------------------------


def test_planned_budgets_are_what_a_bare_run_composes():
    """The planner reads the env configs' budgets without Hydra; Hydra's composition agrees."""
    from mpac.config import compose_config

    sweeps = load_sweeps(ROOT / "sweeps")
    envs = sorted({e for s in sweeps.sweeps.values() for e in s.envs})
    for env in envs:
        for scale in SCALES:
            cfg = compose_config([f"env={env}", f"scale={scale}", "algo=a2c", "run_dir=/tmp/x"])
            assert dict(cfg.budget) == sweeps.budget(env, scale), (env, scale)


def copy_sweeps(tmp_path: Path) -> Path:
    shutil.copytree(ROOT / "sweeps", tmp_path / "sweeps")
    shutil.copytree(ROOT / "workflow" / "schemas", tmp_path / "workflow" / "schemas")
    return tmp_path / "sweeps"


def edit(path: Path, change) -> None:
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data, sort_keys=False))


@pytest.mark.parametrize(
    ("file", "change", "message"),
    [
        (
            "fig1b.yaml",
            lambda d: d["variants"][1].update(overrides=["algo.lr=0.001"]),
            "variant 'mpac' is defined differently",
        ),
        (
            "fig1b.yaml",
            lambda d: d["variants"][0].update(id="baseline"),
            "'a2c' .* and 'baseline' .* are the same run",
        ),
        (
            "fig3.yaml",
            lambda d: d.update(budgets={"small": {"epochs": 3}}),
            "Additional properties",  # budgets live in mpac/conf/env/ only
        ),
        ("fig4.yaml", lambda d: d["envs"].append("cartpole"), "different budgets"),
        ("fig1b.yaml", lambda d: d["envs"].append("lunar"), "unknown env 'lunar'"),
        (
            "fig1b.yaml",
            lambda d: d["variants"][1].update(preferences=["entropy", "speed"]),
            "unknown preference 'speed'",
        ),
        (
            "fig1b.yaml",
            lambda d: d["variants"].append(dict(d["variants"][0])),
            "variant 'a2c' is named twice",
        ),
        ("fig1b.yaml", lambda d: d["variants"][0].update(algo="ppo"), "unknown algo 'ppo'"),
        ("fig1b.yaml", lambda d: d["seeds"].pop("smoke"), "seeds: .* is not valid"),
        ("fig2.yaml", lambda d: d.update(seeds="3-1"), "runs backwards"),
        (
            "demonstrations.yaml",
            lambda d: d["envs"].pop("ms_pacman"),
            "no demonstration source for env ms_pacman",
        ),
    ],
)
def test_a_bad_sweep_is_refused_with_a_clear_message(tmp_path, file, change, message):
    sweeps = copy_sweeps(tmp_path)
    load_sweeps(sweeps)  # the copy is good as it is
    edit(sweeps / file, change)
    with pytest.raises(SweepError, match=message):
        load_sweeps(sweeps)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("artefact: fig2\nenvs: [pendulum\nkind: curves\n", "not valid YAML: while parsing a flow "
         "sequence (line 2, column 7): expected ',' or ']', but got ':' (line 3, column 5)"),
        ("\tartefact: fig2\n", "not valid YAML: while scanning for the next token: found"),
        ("", "is empty"),
        ("- fig2\n", "holds a list, not a mapping of keys"),
        (b"\xff\xfe", "cannot be read: 'utf-8' codec can't decode"),
    ],
)  # fmt: skip
def test_a_sweep_file_that_cannot_be_read_is_one_line_naming_it(tmp_path, text, message):
    sweeps = copy_sweeps(tmp_path)
    path = sweeps / "fig2.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(SweepError) as error:
        load_sweeps(sweeps)
    assert str(error.value).startswith(f"{path}: {message}") and "\n" not in str(error.value)
    plan_ = load_sweeps(sweeps, keep_broken=True)  # the workflow's: set aside, the rest plans
    assert "fig2" in plan_.broken and "fig1b" in plan_.sweeps


def readme_torque_sweep() -> str:
    """The sweep of the README's worked example ("Adding a preference"), as printed there."""
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- torque sweep:.*?-->\n```yaml\n(.*?)```", readme, re.S)
    assert block, "README.md lost its torque sweep"
    return block.group(1)


def test_a_sweep_with_a_new_preference_is_planned_with_no_other_edit(tmp_path):
    """The README's torque sweep, added to a copy of the repository with its committed runs:
    only its torque runs are planned, and the sweep file is the only change to the tree."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.decode()
    repo = tmp_path / "repo"
    for name in filter(None, listed.split("\0")):
        if (ROOT / name).is_file():
            (repo / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, repo / name)
    assert (repo / "mpac" / "preferences" / "torque.py").exists()  # committed with the code
    # the committed runs, current; one committed ahead of the sweep that names it is planned by
    # nothing, so it needs no marker
    named = {v.id for sweep in load_sweeps(ROOT / "sweeps").sweeps.values() for v in sweep.variants}
    for run in (repo / "results").glob("*/runs/*/*/seed*"):
        if (run / "summary.json").exists() and run.parent.name in named:
            mark_current(run)
    subprocess.run([*GIT, "init", "-q"], cwd=repo, check=True)
    commit_all(repo, "the repository as committed")
    (repo / "sweeps" / "torque_pendulum.yaml").write_text(readme_torque_sweep())
    out = snakemake("-n", "-p", "torque_pendulum", cwd=repo)
    text = out.stdout + out.stderr
    cells = {(s, e, v, int(seed)) for s, e, v, seed in WILDCARDS.findall(text)}
    assert cells == {("paper", "pendulum", "mpac-entropy-torque", s) for s in range(10)}
    assert "'preferences=[entropy,torque]'" in text and made(text, "torque_pendulum", 20)
    assert "rule expert:" not in text  # torque needs no demonstrations
    status = subprocess.run(
        ["git", "status", "--porcelain"], cwd=repo, capture_output=True, text=True, check=True
    ).stdout
    assert status.splitlines() == ["?? sweeps/torque_pendulum.yaml"]


LAZY = """from mpac.preferences.base import Preference


class Lazy(Preference):
    \"\"\"Keep the mean probability of the first action at most the threshold.\"\"\"

    name = "lazy"

    def violation(self, batch, out):
        return out.logits.softmax(-1)[:, 0]
"""


def test_the_readmes_new_preference_retrains_nothing_and_its_sweep_only_its_runs(tmp_path):
    """The README's recipe (one module, one config) on a clone of the repository with its
    committed runs as they are: `all` plans no training; a sweep naming it plans its runs."""
    repo = tmp_path / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
    (repo / "mpac" / "preferences" / "lazy.py").write_text(LAZY)
    (repo / "mpac" / "conf" / "preferences" / "lazy.yaml").write_text("lazy:\n  threshold: 0.5\n")
    env = {"PYTHONPATH": str(repo)}
    out = snakemake("-n", "all", cwd=repo, env=env)
    text = out.stdout + out.stderr
    assert not [rule for rule in TRAIN_RULES if f"rule {rule}:" in text], text[-3000:]
    assert "planned again" not in text  # no cached run is stale
    sweep = readme_torque_sweep().replace("torque_pendulum", "lazy_pendulum")
    (repo / "sweeps" / "user").mkdir(exist_ok=True)
    (repo / "sweeps" / "user" / "lazy_pendulum.yaml").write_text(sweep.replace("torque", "lazy"))
    counts, cells = plan(["lazy_pendulum"], repo / "results", cwd=repo)
    assert cells == {("paper", "pendulum", "mpac-entropy-lazy", s) for s in range(10)}
    assert training(counts) == {"train": 10}


def test_a_cut_metrics_file_is_named_and_its_run_planned_again(tmp_path):
    """A cached run counts only while its files are whole: cut short, it is named in one line
    and trained again, and only it."""
    results = tmp_path / "results"
    fill_cache(results)
    run = results / "smoke" / "runs" / "pong" / "a2c" / "seed1"
    metrics = (run / "metrics.csv").read_bytes()
    (run / "metrics.csv").write_bytes(metrics[: len(metrics) // 2])
    out = snakemake("-n", *config_args(results, scale="smoke"), "--", "all")
    counts, cells = plan(["all"], results, scale="smoke")
    assert cells == {("smoke", "pong", "a2c", 1)} and training(counts) == {"train": 1}
    named = [line for line in out.stderr.splitlines() if str(run) in line]
    assert named == [f"  {run}: metrics.csv is not the file its summary.json records (cut or "
                     "edited); planned again"]  # fmt: skip


def test_parse_seeds():
    assert parse_seeds("0-9") == tuple(range(10))
    assert parse_seeds("0,2,5-7") == (0, 2, 5, 6, 7)
    assert parse_seeds([3, 1, 3]) == (1, 3) and parse_seeds(4) == (4,)
    for bad in ("nine", "-1", [True], "", "5-2", 1_000_001):
        with pytest.raises(SweepError):
            parse_seeds(bad)


# -- end to end ----------------------------------------------------------------------------------


def working_tree_copy(dest: Path) -> Path:
    """The files git would commit now (tracked and untracked-not-ignored), without results/."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout
    for name in listed.decode().split("\0"):
        cached = name.startswith("results/") and name != "results/.gitignore"
        if not name or cached or not (ROOT / name).is_file():
            continue
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, dest / name)
    return dest


def fill_reproduction_cache(results: Path) -> None:
    """Every cell of every sweep at its reproduce_at scale (tests/test_reproduction.py's runs)."""
    from tests.test_reproduction import write_run as write_reproduction_run

    for sweep in load_sweeps(ROOT / "sweeps").sweeps.values():
        scale = sweep.reproduce_at
        for cell in sweep.cells(scale):
            budget = sweep.budgets[scale]
            write_reproduction_run(results, scale, cell.env, cell.variant, cell.seed, budget)
            mark_current(Path(cell.run_dir(results, scale)))


def test_report_is_rebuilt_from_a_complete_cache_without_training(tmp_path):
    """`snakemake -n all` plans no training; `snakemake --cores 1 report` writes the report."""
    work = working_tree_copy(tmp_path / "work")
    fill_reproduction_cache(work / "results")
    counts, _ = plan(["all"], work / "results")
    assert training(counts) == {} and counts["table1"] == 1
    report = work / "paper" / "REPRODUCTION.md"
    report.unlink(missing_ok=True)
    out = snakemake("--cores", "1", "report", cwd=work)
    assert "rule train" not in out.stdout + out.stderr
    text = report.read_text()
    assert "| # | claim | what we tested" in text and "**pending" not in text
    assert (work / "paper" / "reproduction" / "fig1a.png").stat().st_size > 5000
    first = report.stat().st_mtime_ns
    snakemake("--cores", "1", "report", cwd=work)  # the same runs and code: it is up to date
    assert report.stat().st_mtime_ns == first

    # When it is remade, from plans (Snakemake runs what it plans; a second build of the same
    # runs is byte for byte the first: tests/test_reproduction.py), not two more builds.
    def remade(*args: str) -> bool:
        out = snakemake("-n", *args, "report", cwd=work)
        return "rule report:" in out.stdout + out.stderr

    assert remade("--forcerun=report")  # remade on request, up to date as it is
    summary = next((work / "results").glob("paper/runs/pendulum/a2c/seed0/summary.json"))
    summary.write_text(summary.read_text() + "\n")  # a run it reads changed: it is remade
    assert remade()
    assert report.stat().st_mtime_ns == first


TABLE1_HTML = "<table><tr><td>Pong</td><td>-20.5</td></tr></table>\n"


def write_artefacts(results: Path, scale: str) -> None:
    """Stand-ins for what `snakemake all` makes from the runs (a PNG per figure, Table 1's files):
    the HTML report only collects files; making them is tested above and in test_reproduction."""
    import matplotlib.pyplot as plt

    plan_ = load_sweeps(ROOT / "sweeps")
    figures = [a for a, s in plan_.sweeps.items() if s.kind in FIGURE_KINDS]
    for name in [*figures, "ale_aggregate", "ale_aggregate-profile"]:
        for ext in ("png", "pdf"):
            path = results / scale / "figures" / f"{name}.{ext}"
            path.parent.mkdir(parents=True, exist_ok=True)
            plt.imsave(path, [[0.0, 1.0], [1.0, 0.0]])
    tables = results / scale / "tables"
    tables.mkdir(parents=True)
    (tables / "table1.md").write_text("| game | A2C |\n|---|---|\n| Pong | -20.5 |\n")
    (tables / "table1.tex").write_text("\\begin{tabular}{ll}\\end{tabular}\n")
    (tables / "table1.csv").write_text("game,ours_a2c_mean\nPong,-20.5\n")
    (tables / "table1.html").write_text(TABLE1_HTML)
    for ext in ("md", "csv", "json"):  # the robustness table, and its grid
        (tables / f"robustness.{ext}").write_text("claim,column,verdict\n1,baseline,supported\n")
    plt.imsave(tables / "robustness.png", [[0.0, 1.0], [1.0, 0.0]])


def test_snakemakes_html_report_shows_the_figures_and_tables(tmp_path):
    """`snakemake --report` from a complete cache: each figure's PNG and Table 1, captioned."""
    results = tmp_path / "results"
    fill_cache(results)
    write_artefacts(results, "smoke")
    html = tmp_path / "report.html"
    start = time.monotonic()
    snakemake("--report", str(html), *config_args(results, scale="smoke"))
    assert time.monotonic() - start < 60
    text = html.read_text()
    for name in [*load_sweeps(ROOT / "sweeps").sweeps, "ale_aggregate", "ale_aggregate-profile"]:
        suffixes = {"table1": ("html", "md", "csv"), "robustness": ("md", "csv", "png")}.get(
            name, ("png",)
        )
        assert all(f"{name}.{suffix}" in text for suffix in suffixes), name
    for caption in ("Pendulum ablation with demonstrations", "performance profile"):
        assert caption in text
    assert base64.b64encode(TABLE1_HTML.encode()).decode() in text  # table1.html, embedded
    assert all(category in text for category in ("Figures", "Peer checks", "Table 1", "Robustness"))


def test_the_html_report_needs_only_the_core_install():
    """`snakemake --report` needs pygments, which Snakemake pulls only with its `reports` extra.
    The test install has it through pytest, so only the dependency itself shows whether README's
    first command can build the report (it once stopped: "pygments must be installed")."""
    import tomllib

    from packaging.requirements import Requirement

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = {(r := Requirement(d)).name.lower(): r for d in project["dependencies"]}
    assert "reports" in core["snakemake"].extras


def test_every_artefact_has_a_caption():
    captions = ROOT / "workflow" / "report"
    for name in [*load_sweeps(ROOT / "sweeps").sweeps, "ale_aggregate"]:
        assert (captions / f"{name}.rst").read_text().strip(), name


# The end-to-end smoke run's seeds: each sweep's smoke seeds (0-2; 0 for the robustness study)
# unless set. CI sets 0-1: two seeds take every code path that three do (each interval, each
# table and figure) in three quarters of the jobs, the ALE ones being 25 s each on an AVX2 CPU.
SMOKE_SEEDS = os.environ.get("MPAC_SMOKE_SEEDS") or None


@pytest.mark.slow
@pytest.mark.skipif(
    os.environ.get("MPAC_SMOKE_E2E") != "1", reason="trains every smoke cell; set MPAC_SMOKE_E2E=1"
)
def test_smoke_scale_makes_every_artefact_and_a_fresh_clone_reuses_the_runs(tmp_path):
    """`snakemake --cores 2 all --config scale=smoke` on a copy of the tree, then a git clone."""
    work = working_tree_copy(tmp_path / "work")
    seeds = {} if SMOKE_SEEDS is None else {"seeds": SMOKE_SEEDS}
    config = [f"{key}={value}" for key, value in {"scale": "smoke", **seeds}.items()]
    n_seeds = 3 if SMOKE_SEEDS is None else len(parse_seeds(SMOKE_SEEDS))  # Table 1's
    started = time.perf_counter()
    built = snakemake("--cores", "2", "all", "--config", *config, cwd=work)
    elapsed = time.perf_counter() - started
    runs_made = re.findall(r"^(?:local)?rule (?:train|expert):", built.stdout + built.stderr, re.M)
    print(f"smoke all: {elapsed:.0f} s")
    for name in ("table1.md", "table1.tex", "table1.csv"):
        text = (work / "results" / "smoke" / "tables" / name).read_text()
        assert "smoke" in text
    for fig in ("fig1a", "fig1b", "fig2", "fig3", "fig4"):
        for ext in ("pdf", "png"):
            assert (work / "results" / "smoke" / "figures" / f"{fig}.{ext}").stat().st_size > 5000
    table = (work / "results" / "smoke" / "tables" / "table1.md").read_text()
    assert table.count(f"(n={n_seeds})") == 14 and "left out" not in table
    counts, _ = plan(["all"], work / "results", scale="smoke", **seeds)
    assert counts == Counter()  # everything is made: nothing to do
    keep = os.environ.get("MPAC_SMOKE_KEEP_RESULTS")
    if keep:  # CI's cluster step compares its SLURM runs with these (tests/test_slurm_cluster.py)
        shutil.copytree(work / "results", keep, ignore=shutil.ignore_patterns("*.pt", "*.staging"))

    # Commit the results as a user would, clone, and plan again: no training, no demonstrations.
    subprocess.run([*GIT, "init", "-q"], cwd=work, check=True)
    commit_all(work, "smoke")
    committed = subprocess.run(
        ["git", "ls-files", "results"], cwd=work, capture_output=True, text=True, check=True
    ).stdout.split()
    assert not [f for f in committed if f.endswith(".pt") or "/demos/" in f or "/logs/" in f]
    # every run trained (and expert) is committed, each with its summary
    assert len([f for f in committed if f.endswith("/summary.json")]) == len(runs_made) > 70
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(work), str(clone)], check=True)
    out = snakemake("-n", "all", "--config", *config, cwd=clone)
    text = out.stdout + out.stderr
    for rule in TRAIN_RULES:
        assert f"rule {rule}:" not in text, text[-3000:]
    assert made(text, "table1")  # tables and figures are rebuilt from the committed runs
