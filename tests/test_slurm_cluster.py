"""The smoke-scale Table 1 on a real (single-node) SLURM cluster, with one job cancelled midway.

Opt-in: ``MPAC_CLUSTER_TESTS=1 python -m pytest -m cluster tests/test_slurm_cluster.py`` (or
``.ci/cluster``). Needs root: ``cluster/slurm_local.sh`` installs and starts slurm-wlm and munge.

What it shows:
  1. ``snakemake table1 --config scale=smoke --workflow-profile profiles/slurm-local-test`` submits
     every training job through ``--executor slurm`` (sbatch, squeue; no accounting);
  2. ``scancel`` of one running training job makes Snakemake report that job as failed, while
     ``keep-going`` finishes every other job;
  3. the same command again trains only the cancelled run and makes the table;
  4. nothing is lost or half-written (every summary.json, no *.tmp, no leftover checkpoint), the
     runs finished before the cancel are untouched, and table and runs equal those of a run
     without cancellation (the local executor in a second clone: training is deterministic
     given the seed).

Seed 0 of each cell only (``MPAC_CLUSTER_SEEDS``, default ``0``): 14 training jobs, enough for a
queue on the 2-CPU node and a job to catch midway; the smoke seeds 0-2 would only make it longer.
The reference of step 4 trains in its clone, unless ``MPAC_CLUSTER_REFERENCE`` names a results
folder of local-executor runs of this commit (CI: the end-to-end smoke step's, kept with
``MPAC_SMOKE_KEEP_RESULTS``): then its runs of the planned cells are copied into the clone, which
only aggregates them into the table (the reuse of committed runs that step checks).

``MPAC_CLUSTER_TRAIN=N`` (with a reference) has SLURM train only N of the planned runs, the first
N in path order (at least 2: one to cancel, one to finish beside it); the others are copied from
the reference into the SLURM clone first, so its plan must leave them alone. CI: 4 (a queue on the
2-CPU node, a2c and M-PAC): 248 s against 501 s for all 14, back to back on a 2-core AVX2
machine beside two training runs.

Everything runs in fresh ``git clone``s in a temp dir, so the repository's results stay as they
are. ``MPAC_CLUSTER_WORKTREE=1`` copies uncommitted changes into the clones (to try them out).
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from mpac.plan.layout import STAGING_SUFFIX, run_dir, staging_dir

pytestmark = [
    pytest.mark.cluster,
    pytest.mark.skipif(
        os.environ.get("MPAC_CLUSTER_TESTS") != "1",
        reason="starts a SLURM cluster and trains the smoke Table 1; set MPAC_CLUSTER_TESTS=1",
    ),
]

REPO = Path(__file__).resolve().parents[1]
SCALE = "smoke"
TRAIN_RULE = "train"  # workflow/rules/train.smk
PROFILE = "profiles/slurm-local-test"
SEEDS = os.environ.get("MPAC_CLUSTER_SEEDS", "0")
TRAIN_ON_SLURM = os.environ.get("MPAC_CLUSTER_TRAIN")  # how many runs SLURM trains; None: all
TARGET = ["table1", "--config", f"scale={SCALE}", f"seeds={SEEDS}"]
TIMING_COLUMNS = {"wall_s", "sps"}  # metrics.csv columns that depend on the machine's load
RUN_STABLE_KEYS = (
    "final_score",
    "final_score_std",
    "final_lambdas",
    "env_steps",
    "updates",
    "config_hash",
    "seed",
    "env",
    "algo",
    "preferences",
)


def log(msg: str) -> None:
    print(f"[cluster-test {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


@pytest.fixture(scope="module")
def slurm_env():
    """A running single-node cluster; the environment its clients need. Stopped at the end."""
    # A short path of its own: munge's socket path must stay under ~100 characters.
    scratch = Path(tempfile.mkdtemp(prefix="mpac-slurm-"))
    script = REPO / "cluster" / "slurm_local.sh"
    env = os.environ | {"SLURM_CONF": str(scratch / "slurm.conf")}
    started = time.monotonic()

    def interrupted(signum, frame):
        # `timeout` (.ci/cluster) sends SIGTERM: unwind like Ctrl-C so the daemons are stopped.
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupted)
    try:
        subprocess.run([script, "up", scratch], check=True, timeout=600)
        log(f"cluster up in {time.monotonic() - started:.0f} s ({scratch})")
        yield env
    finally:
        stopping = time.monotonic()
        subprocess.run([script, "down", scratch], check=False, timeout=120)
        log(f"cluster down in {time.monotonic() - stopping:.0f} s")
        shutil.rmtree(scratch, ignore_errors=True)
        signal.signal(signal.SIGTERM, previous)


def clone(dest: Path) -> Path:
    """A fresh clone of HEAD without any cached results of this scale, so everything trains."""
    subprocess.run(["git", "clone", "-q", "--no-hardlinks", str(REPO), str(dest)], check=True)
    if os.environ.get("MPAC_CLUSTER_WORKTREE") == "1":
        files = subprocess.run(
            ["git", "ls-files", "-co", "--exclude-standard", "-z"],
            cwd=REPO,
            check=True,
            capture_output=True,
        ).stdout.split(b"\0")
        for name in filter(None, (f.decode() for f in files)):
            if (REPO / name).is_file() and not name.startswith("results/"):
                (dest / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(REPO / name, dest / name)
    shutil.rmtree(dest / "results" / SCALE, ignore_errors=True)
    return dest


def workflow_env(base: dict, workdir: Path) -> dict:
    """Jobs run `python -m mpac...` through SLURM (sbatch --export=ALL): the venv's python first
    on PATH, and the clone's own package, not the editable install of the main checkout."""
    venv_bin = str(Path(sys.executable).parent)
    return base | {"PATH": f"{venv_bin}:{base['PATH']}", "PYTHONPATH": str(workdir)}


def snakemake(*args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", *TARGET, *args]


def run_dirs(workdir: Path) -> list[Path]:
    return sorted(
        p.parent
        for p in (workdir / "results" / SCALE / "runs").glob("*/*/seed*/*")
        if p.name in ("summary.json", "metrics.csv", "config.yaml")
    )


def expected_runs(workdir: Path, env: dict) -> list[Path]:
    """The run folders Table 1 needs at this scale, from the workflow's own plan (a dry run)."""
    out = subprocess.run(
        snakemake("--cores", "1", "--dry-run", "--forceall", "--printshellcmds"),
        cwd=workdir,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    dirs = {  # a job trains into <run>.staging and is moved into <run> when it finishes
        token.split("=", 1)[1].removesuffix(STAGING_SUFFIX)
        for token in out.stdout.split()
        if token.startswith("run_dir=")
    }
    assert dirs, f"no training jobs planned:\n{out.stdout}\n{out.stderr}"
    return sorted(workdir / d for d in dirs)


def squeue(env: dict) -> list[tuple[str, str, str]]:
    """(job id, state, comment) of this cluster's jobs; the SLURM plugin writes
    ``rule_<rule>_wildcards_<values joined by _>`` into the comment."""
    out = subprocess.run(
        ["squeue", "-h", "-o", "%i|%T|%k"], env=env, check=True, capture_output=True, text=True
    ).stdout
    return [tuple(line.split("|", 2)) for line in out.splitlines() if line.strip()]


def run_dir_of(comment: str, workdir: Path) -> Path:
    """The run folder of a training job, from ``rule_train_wildcards_smoke_ms_pacman_a2c_3_<id>``
    (scale, env, variant, seed: only env may contain '_')."""
    values = comment.removeprefix(f"rule_{TRAIN_RULE}_wildcards_")
    scale_env, variant, seed, _identity = values.rsplit("_", 3)  # the marker's identity last
    scale, env = scale_env.split("_", 1)
    return Path(run_dir(workdir / "results", scale, env, variant, seed))


def cancel_one_running_training_job(proc: subprocess.Popen, workdir: Path, env: dict):
    """scancel a training job in the middle of its first epoch; return (job id, run folder).

    Midway: mpac.train has built its trainer and written its first metrics row (the evaluation
    before any update), so its staging folder holds partial outputs, but no checkpoint yet. From
    there the rerun starts the run afresh and must reproduce it exactly; an ALE run resumed from
    a checkpoint re-seeds its envs (mpac/trainer.py) and may differ. A job already past its first
    checkpoint is left alone and the next one is watched."""
    deadline = time.monotonic() + 900
    while time.monotonic() < deadline:
        assert proc.poll() is None, "snakemake ended before a training job could be cancelled"
        for job_id, state, comment in squeue(env):
            if state != "RUNNING" or not comment.startswith(f"rule_{TRAIN_RULE}_wildcards_"):
                continue
            run = run_dir_of(comment, workdir)
            staged = Path(staging_dir(run))  # where the job writes until it finishes
            if (staged / "metrics.csv").exists() and not (staged / "checkpoint.pt").exists():
                subprocess.run(["scancel", job_id], env=env, check=True)
                rows = len((staged / "metrics.csv").read_text().splitlines()) - 1
                log(
                    f"scancel {job_id} ({staged.relative_to(workdir)}): {rows} metrics row(s), "
                    f"checkpoint: {(staged / 'checkpoint.pt').exists()}"
                )
                return job_id, run
        time.sleep(0.2)
    pytest.fail("no training job caught in its first epoch within 900 s")


def summaries(workdir: Path) -> dict[str, dict]:
    return {
        str(p.parent.relative_to(workdir)): json.loads(p.read_text())
        for p in (workdir / "results" / SCALE / "runs").glob("*/*/seed*/summary.json")
    }


def stable_metrics(run: Path) -> list[dict]:
    with open(run / "metrics.csv", newline="") as f:
        return [
            {k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(f)
        ]


def table_csv(workdir: Path) -> list[dict]:
    with open(workdir / "results" / SCALE / "tables" / "table1.csv", newline="") as f:
        return list(csv.DictReader(f))


def slurm_trains(runs: list[Path]) -> list[Path]:
    """The runs SLURM is to train (``MPAC_CLUSTER_TRAIN``): the first N, else all."""
    if TRAIN_ON_SLURM is None:
        return runs
    n = int(TRAIN_ON_SLURM)
    assert n >= 2, f"MPAC_CLUSTER_TRAIN={n}: at least 2 (one is cancelled)"
    assert os.environ.get("MPAC_CLUSTER_REFERENCE"), "MPAC_CLUSTER_TRAIN needs a reference"
    return runs[:n]


def reuse_reference_runs(ref: Path, runs: list[Path]) -> int:
    """Copy the runs ``MPAC_CLUSTER_REFERENCE`` (a results folder, local executor, this commit)
    has of the planned cells into the reference clone; return how many. The clone's workflow
    then trains only what is missing (the marker of another identity counts as missing).
    """
    source = os.environ.get("MPAC_CLUSTER_REFERENCE")
    if not source:
        return 0
    copied = 0
    for run in runs:  # results/<scale>/runs/<env>/<variant>/seed<s>
        there = Path(source, *run.parts[1:])
        if (there / "summary.json").exists():
            shutil.copytree(there, ref / run, ignore=shutil.ignore_patterns("*.pt"))
            copied += 1
    return copied


def timed(
    cmd: list[str], workdir: Path, env: dict, logfile: Path, timeout: int
) -> tuple[int, float]:
    started = time.monotonic()
    with open(logfile, "w") as out:
        rc = subprocess.run(
            cmd, cwd=workdir, env=env, stdout=out, stderr=subprocess.STDOUT, timeout=timeout
        ).returncode
    return rc, time.monotonic() - started


def test_table1_on_slurm_survives_a_cancelled_job(slurm_env, tmp_path):
    work = clone(tmp_path / "cluster")
    env = workflow_env(slurm_env, work)
    expected = expected_runs(work, env)
    log(f"{len(expected)} training runs planned at scale {SCALE}")
    on_slurm = slurm_trains(expected)
    if on_slurm != expected:  # the rest come from the reference, as committed runs would
        rest = [run.relative_to(work) for run in expected if run not in on_slurm]
        assert reuse_reference_runs(work, rest) == len(rest), "the reference lacks runs"
        log(f"{len(rest)} copied from the reference; SLURM trains {len(on_slurm)}")

    # --- 1. the workflow on SLURM; one running training job cancelled midway -----------------
    cmd = snakemake("--workflow-profile", PROFILE)
    log1 = tmp_path / "pass1.log"
    started = time.monotonic()
    with open(log1, "w") as out:
        proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=out, stderr=subprocess.STDOUT)
        try:
            job_id, cancelled = cancel_one_running_training_job(proc, work, env)
            rc1 = proc.wait(timeout=3600)
        finally:
            if proc.poll() is None:
                proc.kill()
    pass1_s = time.monotonic() - started
    text1 = log1.read_text()
    log(f"pass 1 (cancel {job_id}): rc={rc1} in {pass1_s:.0f} s")
    # the submissions themselves: a failed job's SLURM log, printed whole, holds its own rule line
    submitted = len(re.findall(rf"submitted with SLURM jobid \d+ \(log: \S+/rule_{TRAIN_RULE}/",
                               text1))  # fmt: skip
    assert submitted == len(on_slurm), f"SLURM was given {submitted} runs, not {len(on_slurm)}"
    assert cancelled in on_slurm
    assert rc1 != 0, f"snakemake did not report the cancelled job:\n{text1[-3000:]}"
    assert f"SLURM-job '{job_id}' failed" in text1 and "CANCELLED" in text1, text1[-3000:]
    assert not (cancelled / "summary.json").exists(), "a cancelled run published a result"
    done_before = {
        p: (p / "summary.json").stat().st_mtime_ns
        for p in expected
        if (p / "summary.json").exists()
    }
    # keep-going: everything but the cancelled run finished
    assert set(done_before) == set(expected) - {cancelled}, text1[-3000:]

    # --- 2. the same command again completes it ----------------------------------------------
    rc2, pass2_s = timed(cmd, work, env, tmp_path / "pass2.log", timeout=3600)
    text2 = (tmp_path / "pass2.log").read_text()
    log(f"pass 2 (rerun): rc={rc2} in {pass2_s:.0f} s")
    assert rc2 == 0, text2[-3000:]
    trained_again = [line for line in text2.splitlines() if line.startswith(f"rule {TRAIN_RULE}:")]
    assert len(trained_again) == 1, f"the rerun trained {len(trained_again)} runs, not 1"

    # --- 3. nothing lost, nothing half-written ------------------------------------------------
    for run in expected:
        assert (run / "summary.json").exists(), run
        assert not (run / "checkpoint.pt").exists(), f"leftover checkpoint in {run}"
    for run, mtime in done_before.items():
        assert (run / "summary.json").stat().st_mtime_ns == mtime, f"{run} was trained again"
    half = [p for p in (work / "results").rglob("*") if p.name.endswith(".tmp")]
    assert not half, f"half-written files: {half}"
    assert set(run_dirs(work)) == set(expected), "runs outside the plan"
    resumed = json.loads((cancelled / "summary.json").read_text())["resumed"]
    log(f"cancelled run {'resumed from its checkpoint' if resumed else 'retrained afresh'}")

    # --- 4. the same table as a run without cancellation (local executor) ---------------------
    ref = clone(tmp_path / "reference")
    reused = reuse_reference_runs(ref, [run.relative_to(work) for run in expected])
    ref_env = workflow_env(os.environ | {}, ref)
    rc3, ref_s = timed(snakemake("--cores", "2"), ref, ref_env, tmp_path / "reference.log", 3600)
    text3 = (tmp_path / "reference.log").read_text()
    trained = sum(line.startswith(f"rule {TRAIN_RULE}:") for line in text3.splitlines())
    log(f"reference (local executor, no cancel): rc={rc3} in {ref_s:.0f} s, {reused} runs "
        f"reused from {os.environ.get('MPAC_CLUSTER_REFERENCE')}, {trained} trained")  # fmt: skip
    assert rc3 == 0, text3[-3000:]
    # a reused run trained again was of another identity than this commit's (an old or edited tree)
    assert reused + trained == len(expected), f"{reused} reused, {trained} trained: {text3[-2000:]}"

    ours, theirs = summaries(work), summaries(ref)
    assert sorted(ours) == sorted(theirs)
    for name in ours:
        a = {k: ours[name].get(k) for k in RUN_STABLE_KEYS}
        b = {k: theirs[name].get(k) for k in RUN_STABLE_KEYS}
        # A run resumed from a checkpoint (the cancel raced the first one) re-seeds its ALE envs.
        note = " (resumed from a checkpoint)" if ours[name].get("resumed") else ""
        assert a == b, f"{name}{note}: {a} != {b}"
        assert stable_metrics(work / name) == stable_metrics(ref / name), name
    table, ref_table = table_csv(work), table_csv(ref)
    seed_counts = [
        {k: v for k, v in row.items() if k == "env" or k.endswith("_n")} for row in table
    ]
    assert seed_counts == [
        {k: v for k, v in row.items() if k == "env" or k.endswith("_n")} for row in ref_table
    ]
    assert table == ref_table
    log(f"table equal to the reference; seed counts {seed_counts}")
