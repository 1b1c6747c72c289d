"""Vouching (mpac/plan/vouch.py): a change that moves no number keeps the cached runs current.

On a copy of the repository: two cached smoke runs of M-PAC (entropy + conserve), one on
Pendulum (fp32) and one on Pong (bf16 autocast, forced, so on any machine), made by the workflow;
then a change that takes conserve's forward pass of the previous policy out of autocast, a no-op
for fp32 runs that moves the numbers of bf16 ones. The vouch keeps the Pendulum run current and
leaves the Pong run stale for the workflow to rerun; its record can be checked again.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_workflow import GIT, commit_all, plan, snakemake, training, working_tree_copy

SWEEP = """artefact: vouch_{env}
title: "M-PAC on {env}"
kind: curves
reproduce_at: smoke
envs: [{env}]
variants:
  - {{id: mpac-{precision_name}, label: "M-PAC (entropy + conserve)", algo: mpac,
     preferences: [entropy, conserve], overrides: [precision={precision_name}]}}
seeds: {{paper: 0, medium: 0, small: 0, smoke: 0}}
"""
CONSERVE = "mpac/preferences/conserve.py"
PRECISION = {"pendulum": "fp32", "pong": "bf16"}
CAST = ("        with torch.no_grad():\n            previous_logits",
        "        with torch.no_grad(), torch.autocast('cpu', enabled=False):\n"
        "            previous_logits")  # fmt: skip


def vouch(repo: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(repo), "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "mpac.plan.vouch", *args], cwd=repo,
                          capture_output=True, text=True, env=env)  # fmt: skip


def git_head(repo: Path) -> str:
    out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True)
    return out.stdout.strip()


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """A copy of the repository with two cached runs made by its first commit."""
    repo = working_tree_copy(tmp_path_factory.mktemp("vouch") / "repo")
    (repo / "sweeps" / "user").mkdir(exist_ok=True)
    for env in ("pendulum", "pong"):
        sweep = SWEEP.format(env=env, precision_name=PRECISION[env])
        (repo / "sweeps" / "user" / f"vouch_{env}.yaml").write_text(sweep)
    subprocess.run([*GIT, "init", "-q"], cwd=repo, check=True)
    commit_all(repo, "base")
    snakemake("--cores", "2", "vouch_pendulum", "vouch_pong", cwd=repo)
    return repo


def test_a_no_op_for_fp32_keeps_fp32_runs_and_reruns_the_others(repo):
    base = git_head(repo)
    runs = {env: repo / "results" / "smoke" / "runs" / env / f"mpac-{PRECISION[env]}" / "seed0"
            for env in ("pendulum", "pong")}  # fmt: skip
    before = {env: (run / "metrics.csv").read_bytes() for env, run in runs.items()}
    assert plan(["vouch_pendulum", "vouch_pong"], repo / "results", cwd=repo)[1] == set()

    path = repo / CONSERVE
    assert CAST[0] in path.read_text(), f"{CONSERVE} changed: update this test's edit"
    path.write_text(path.read_text().replace(*CAST))
    refused = vouch(repo, "--base", base)
    assert refused.returncode == 2 and "uncommitted changes" in refused.stderr  # names no code
    commit_all(repo, "conserve: the previous policy's forward pass in fp32")
    out = snakemake("-n", "vouch_pendulum", "vouch_pong", cwd=repo)
    assert f"  {CONSERVE} changed: 2 runs (atari 1, classic 1)" in out.stderr

    done = vouch(repo, "--base", base)
    assert done.returncode == 1, done.stderr  # one group differs
    assert "1 cached products stay current" in done.stderr
    counts, cells = plan(["vouch_pendulum", "vouch_pong"], repo / "results", cwd=repo)
    assert cells == {("smoke", "pong", "mpac-bf16", 0)} and training(counts) == {"train": 1}
    records = list((repo / "results" / "vouched").glob("*.json"))
    assert len(records) == 1
    record = json.loads(records[0].read_text())
    assert record["base"] == base and record["head"] == git_head(repo)
    verdicts = {entry["env"]: entry["equal"] for entry in record["compared"]}
    assert verdicts == {"pendulum": True, "pong": False}
    marker = next(runs["pendulum"].glob("identity-*.json"))
    assert json.loads(marker.read_text())["vouched"] == str(records[0].relative_to(repo))
    assert {env: (run / "metrics.csv").read_bytes() for env, run in runs.items()} == before

    again = vouch(repo, "--check", str(records[0].relative_to(repo)))
    assert again.returncode == 0, again.stderr
    assert "as recorded" in again.stderr


def test_a_change_that_moves_the_numbers_of_every_run_is_refused(repo):
    base = git_head(repo)
    path = repo / "mpac" / "objective.py"
    line = "total = policy_loss + value_coef * value_loss"
    assert line in path.read_text(), "objective.py changed: update this test's edit"
    path.write_text(path.read_text().replace(line, line.replace("value_coef", "1.5 * value_coef")))
    commit_all(repo, "the value loss weighted 1.5x")
    done = vouch(repo, "--base", base)
    assert done.returncode == 1 and "0 cached products stay current" in done.stderr, done.stderr
