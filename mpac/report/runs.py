"""Finished runs of a cell group, read from ``results/<scale>/runs/<env>/<variant>/seed<s>/`` by
:func:`read_run` alone. A run counts when its files are whole (:func:`mpac.runcheck.run_problem`),
made at the sweep's scale and budget and, where the caller gives it, of the expected identity; the
seeds of a group must be runs of one config. Anything else is listed as missing or stale, so that a
table shows fewer seeds rather than quietly averaging over fewer.
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from mpac.config import config_hash
from mpac.identity import causes
from mpac.plan.layout import run_dir
from mpac.plan.sweeps import Cell, Plan, Sweep, Variant, describe_budget
from mpac.runcheck import markers, read_marker, run_problem


@dataclass
class Run:
    seed: int
    path: Path
    metrics: pd.DataFrame
    summary: dict
    config: dict | None = None  # the resolved config.yaml, where the run has one

    @property
    def final_score(self) -> float:
        return float(self.summary["final_score"])

    @property
    def trained(self) -> pd.DataFrame:
        """The metrics of the epochs after step 0 (the evaluation before training left out)."""
        return self.metrics[self.metrics["env_steps"] > 0]


@dataclass
class RunSet:
    """The runs of one (env, variant) over the seeds asked for."""

    env: str
    variant: Variant
    seeds: tuple[int, ...]
    runs: dict[int, Run] = field(default_factory=dict)
    stale: dict[int, str] = field(default_factory=dict)  # seed -> why it was left out

    @property
    def missing(self) -> list[int]:
        return [s for s in self.seeds if s not in self.runs and s not in self.stale]

    @property
    def left_out(self) -> list[int]:
        return [s for s in self.seeds if s not in self.runs]

    @property
    def n(self) -> int:
        return len(self.runs)

    def threshold(self, pref: str) -> float:
        """The constraint threshold of ``pref`` (one for every run and epoch)."""
        return float(next(iter(self.runs.values())).metrics[f"threshold/{pref}"].iloc[0])

    def fingerprint(self, *columns: str) -> tuple:
        """The runs' ``columns``, seed by seed: equal for two groups whose runs are one set."""
        return tuple((s, r.metrics[list(columns)].to_numpy().tobytes())
                     for s, r in sorted(self.runs.items()))  # fmt: skip

    def final_scores(self) -> np.ndarray:
        return np.array([self.runs[s].final_score for s in sorted(self.runs)], dtype=np.float64)

    def curve_matrix(self, column: str) -> tuple[np.ndarray, np.ndarray]:
        """``(env_steps, matrix)``: one row per seed, one column per evaluation point (the
        union of the runs' ``env_steps``; a run without a point has NaN there)."""
        frames = [r.metrics.set_index("env_steps")[column]
                  for _, r in sorted(self.runs.items()) if column in r.metrics.columns]  # fmt: skip
        if not frames:
            return np.array([]), np.zeros((0, 0))
        joined = pd.concat(frames, axis=1).sort_index()
        return joined.index.to_numpy(), joined.to_numpy(dtype=np.float64).T

    def config_value(self, *keys: str) -> object | None:
        """A value of the runs' config (``num_envs`` is ``config_value("env", "num_envs")``)."""
        value: object = next((r.config for r in self.runs.values() if r.config is not None), None)
        for key in keys:
            value = value.get(key) if isinstance(value, dict) else None
        return value


Groups = dict[tuple[str, str], RunSet]  # (env, variant id) -> its runs


def num_envs(runsets: Iterable[RunSet]) -> int | None:
    """The parallel envs of the first group whose runs record them (a sweep's groups share it)."""
    return next((int(n) for rs in runsets if (n := rs.config_value("env", "num_envs"))), None)


def budget_text(sweep: Sweep, scale: str, runsets: Iterable[RunSet]) -> str:
    """The sweep's budget at ``scale``, in env steps where its runs record their envs."""
    return describe_budget(sweep.budgets[scale], num_envs(runsets))


def read_run(run_dir: str | Path, seed: int) -> tuple[Run | None, str | None]:
    """The one place the report reads a run folder: ``(run, None)``, or ``(None, why)`` for a
    damaged run (named on stderr), or ``(None, None)`` unless ``summary.json`` and
    ``metrics.csv`` are both there (``mpac.train`` writes the summary last)."""
    run_dir = Path(run_dir)
    summary_path, metrics_path = run_dir / "summary.json", run_dir / "metrics.csv"
    if not (summary_path.exists() and metrics_path.exists()):
        return None, None
    problem = run_problem(run_dir)
    if problem:
        print(f"mpac.report: warning: left out {problem}", file=sys.stderr)
        return None, f"damaged files ({problem.removeprefix(f'{run_dir}: ')})"
    config_path = run_dir / "config.yaml"
    config = OmegaConf.to_container(OmegaConf.load(config_path)) if config_path.exists() else None
    summary = json.loads(summary_path.read_text())
    return Run(seed, run_dir, pd.read_csv(metrics_path), summary, config), None


def stale_reason(run: Run, env: str, scale: str, budget: dict[str, int],
                 variant: Variant) -> str | None:  # fmt: skip
    """Why a run does not belong to this cell (another env, scale, budget, or the learner or
    preferences of another variant), or None."""
    summary = run.summary
    if summary.get("env") != env:
        return f"env {summary.get('env')!r}"
    if summary.get("algo", variant.algo) != variant.algo:
        return f"algo {summary.get('algo')!r}, not the variant's {variant.algo!r}"
    made_with = summary.get("preferences", list(variant.preferences))
    if sorted(made_with) != sorted(variant.preferences):
        return f"preferences {made_with}, not the variant's {list(variant.preferences)}"
    if summary.get("scale") != scale:
        return f"scale {summary.get('scale')!r}"
    if summary.get("budget") != budget:
        return f"budget {summary.get('budget')}"
    return None


def identity_problem(run: Run, expected: dict) -> str | None:
    """Why a run is not of its expected identity (its marker is another), or None."""
    found = markers(run.path)
    if not found:
        return None  # a hand-made cache without markers is read as it is
    if found[-1].name.startswith(f"identity-{expected['identity']}"):
        return None
    return f"other code: {'; '.join(causes(read_marker(found[-1]), expected))}"


def collect(results: str | Path, scale: str, env: str, variant: Variant, seeds: tuple[int, ...],
            budget: dict[str, int],
            expected: Callable[[int], dict] | None = None) -> RunSet:  # fmt: skip
    """Load the finished runs of ``(env, variant)``; the others are missing or stale (another
    env, scale or budget, and with ``expected``, seed -> its expected identity's manifest,
    another identity)."""
    runset = RunSet(env, variant, tuple(seeds))
    for seed in seeds:
        run, why = read_run(run_dir(results, scale, env, variant.id, seed), seed)
        if run is not None:
            why = stale_reason(run, env, scale, budget, variant) or (
                identity_problem(run, expected(seed)) if expected else None)  # fmt: skip
            if why is None:
                runset.runs[seed] = run
        if why:
            runset.stale[seed] = why
    _keep_one_config(runset)
    return runset


def load_groups(plan: Plan, artefacts: list[str], results: str | Path, scale: str,
                seeds: tuple[int, ...] | None = None) -> dict[str, Groups]:  # fmt: skip
    """Each artefact's groups at ``scale`` (by default its ``reproduce_at``), each run checked
    against the identity this checkout expects of it."""
    from mpac.plan.current import Expected

    expected = Expected(plan, str(results))
    groups: dict[str, Groups] = {}
    for name in artefacts:
        sweep, at = plan.sweeps[name], plan.scale_of(name, scale)
        chosen = seeds if seeds is not None else sweep.seeds[at]
        groups[name] = {
            (env, v.id): collect(results, at, env, v, chosen, sweep.budgets[at],
                                 lambda s, e=env, v=v, at=at: expected.run(at, Cell(e, v, s)))
            for env in sweep.envs
            for v in sweep.variants
        }  # fmt: skip
    return groups


def _keep_one_config(runset: RunSet) -> None:
    """The seeds of a cell must be runs of one config (hashed less the seed): keep the runs of
    the most common (ties to the one of the lowest seed), list the rest."""
    values = {seed: None if run.config is None else
              config_hash(OmegaConf.create(run.config), ignore_seed=True)
              for seed, run in runset.runs.items()}  # fmt: skip
    if len(set(values.values())) <= 1:
        return
    counts = Counter(values.values())
    keep = max(counts, key=lambda v: (counts[v], -min(s for s in values if values[s] == v)))
    for seed, value in values.items():
        if value != keep:
            del runset.runs[seed]
            runset.stale[seed] = f"config {value}, not the other seeds' {keep}"


def seeds_text(seeds: Iterable[int]) -> str:
    """``0-9`` or ``0-2,5,7``: compact seed lists for captions."""
    spans: list[list[int]] = []
    for s in sorted(seeds):
        if spans and s == spans[-1][-1] + 1:
            spans[-1].append(s)
        else:
            spans.append([s])
    return ",".join(str(s[0]) if len(s) == 1 else f"{s[0]}-{s[-1]}" for s in spans) or "none"


def left_out_notes(runsets: list[RunSet]) -> list[str]:
    """One line per group with runs left out: which seeds are missing, which are stale and why."""
    notes = []
    for rs in runsets:
        if rs.missing:
            notes.append(f"{rs.env} / {rs.variant.id}: missing seeds {seeds_text(rs.missing)}")
        by_reason: dict[str, list[int]] = {}
        for seed, why in sorted(rs.stale.items()):
            by_reason.setdefault(why, []).append(seed)
        for why, seeds in by_reason.items():  # one note per reason: seeds 0-9, not ten notes
            which = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds_text(seeds)}"
            notes.append(f"{rs.env} / {rs.variant.id}: {which} left out (made with {why})")
    return notes
