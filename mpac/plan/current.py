"""Which cached runs are current: each product's expected identity, and why one is stale.

Every product of the workflow (a run, an expert, a demonstration file) carries one identity
marker, ``identity-<id>.json`` (:mod:`mpac.identity`), written when the product is put in place
(:mod:`mpac.plan.stage`). The workflow asks for the marker of the identity this checkout
expects (:func:`wanted_marker`): a product whose marker is another, or whose files are not whole
(:func:`mpac.runcheck.run_problem`), lacks the file asked for and is planned again.

A whole product of the expected identity has its own marker asked for. A damaged one of the
expected identity is asked for under the other of its two names (``identity-<id>.json`` and
``identity-<id>.remade.json``), the one that is not there, so it too is planned again.
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from mpac.identity import MARKER_RE, PACKAGE, Kind, causes, kind_parts, manifest
from mpac.plan import layout
from mpac.plan.sweeps import Cell, DemoSource, Plan, budget_overrides, train_overrides
from mpac.runcheck import markers, read_marker, run_problem
from mpac.runio import demos_digest

REMADE = ".remade"  # the marker's other name: a damaged product of the expected identity
LEGACY = "made before run identities (a numerics-<version> marker): python -m mpac.plan.vouch"


# ----------------------------------------------------------------------------- what a job runs
def expert_overrides(source: DemoSource, scale: str) -> list[str]:
    """The ``mpac.expert`` overrides of an env's expert."""
    return [f"env={source.env}", f"seed={source.expert_seed}", f"scale={scale}",
            *budget_overrides(source.expert_budgets[scale]), *source.expert_overrides]  # fmt: skip


def demos_overrides(source: DemoSource, scale: str) -> list[str]:
    """The ``mpac.demos`` arguments of an env's demonstrations (beside policy= and out=)."""
    size = source.demo_size[scale]
    return [f"env={source.env}", f"seed={source.demo_seed}", *[f"{k}={v}" for k, v in size.items()]]


def demos_recorded(source: DemoSource, scale: str) -> list[str]:
    """What ``mpac.demos`` composes and reads for an env's demonstrations (its identity's
    overrides): it plays the expert's policy with A2C's config and no preferences."""
    return ["algo=a2c", "preferences=[]", *demos_overrides(source, scale), "policy=expert"]


# ----------------------------------------------------------------------------- expected identities
class Expected:
    """This checkout's identity of every product of a plan (computed once per product)."""

    def __init__(self, plan: Plan, results: str | Path, package: Path = PACKAGE) -> None:
        self.plan, self.results, self.package = plan, str(results), package
        self._parts: dict[Kind, tuple[dict[str, str], dict[str, str]]] = {}

    def _kind_parts(self, kind: Kind) -> tuple[dict[str, str], dict[str, str]]:
        if kind not in self._parts:
            self._parts[kind] = kind_parts(kind, self.package)
        return self._parts[kind]

    def _manifest(self, entry: str, overrides: list[str], reads: dict[str, str] | None = None):
        return manifest(entry, overrides, reads, self.package, parts=self._kind_parts)

    @cache  # noqa: B019 (one per planning process)
    def expert(self, scale: str, env: str) -> dict[str, Any]:
        return self._manifest("expert", expert_overrides(self.plan.demo_sources[env], scale))

    @cache  # noqa: B019
    def demos(self, scale: str, env: str) -> dict[str, Any]:
        reads = {"policy": self.expert(scale, env)["identity"]}
        return self._manifest("demos", demos_recorded(self.plan.demo_sources[env], scale), reads)

    def run_overrides(self, scale: str, cell: Cell) -> list[str]:
        needs = cell.variant.needs_demos
        demos = layout.demos_file(self.results, scale, cell.env) if needs else None
        return train_overrides(cell, scale, self.plan.budget(cell.env, scale), demos)

    def run_reads(self, scale: str, cell: Cell) -> dict[str, str]:
        if not cell.variant.needs_demos:
            return {}
        return {"demos": self.demos(scale, cell.env)["identity"]}

    @cache  # noqa: B019
    def run(self, scale: str, cell: Cell) -> dict[str, Any]:
        overrides = self.run_overrides(scale, cell)
        return self._manifest("run", overrides, self.run_reads(scale, cell))


# ----------------------------------------------------------------------------- a product's state
@dataclass(frozen=True)
class State:
    """What the workflow asks of one product folder: the marker, and why it is not current."""

    folder: str
    marker: str  # the file name to ask for
    cause: str | None = None  # None: current and whole
    cached: bool = False  # a made product (any marker) is there


def marker_name(identity: str, remade: bool = False) -> str:
    return f"identity-{identity}{REMADE if remade else ''}.json"


def state(folder: str | Path, expected: dict[str, Any], problem: str | None = None) -> State:
    """The marker to ask for in ``folder``, given the expected manifest; ``problem``: why its
    files are not whole (None: whole), as :func:`mpac.runcheck.run_problem` says."""
    folder = str(folder)
    found = markers(folder)
    want = marker_name(expected["identity"])
    if not found:
        if any(Path(folder).glob(f"{layout.LEGACY_PREFIX}*")):
            return State(folder, want, LEGACY, True)
        return State(folder, want, "not made yet")
    have = found[-1]
    made = read_marker(have)
    match = MARKER_RE.match(have.name)
    if match and match.group(1) == expected["identity"]:
        if problem is None:
            return State(folder, have.name, None, True)
        other = marker_name(expected["identity"], remade=not match.group(2))
        return State(folder, other, f"damaged: {problem.removeprefix(folder + ': ')}", True)
    return State(folder, want, "; ".join(causes(made, expected)), True)


def run_state(expected: dict[str, Any], folder: str | Path, demos_file: str | None) -> State:
    """A run's state: its identity, its files, and (when the file is here) its demonstrations:
    a run is stale once the demonstration file it read is replaced by another."""
    problem = run_problem(folder) if markers(folder) else None
    if problem is None and demos_file and Path(demos_file).exists():
        summary = Path(folder, "summary.json")
        read = _demos_read(summary) if summary.exists() else None
        if read is not None and read != _content(demos_file):
            problem = f"its demonstration file {demos_file} is not the one it read"
    return state(folder, expected, problem)


def _demos_read(summary: Path) -> str | None:
    return json.loads(summary.read_text()).get("demos_sha256")


@cache
def _content(path: str) -> str:
    return demos_digest(path)


# ----------------------------------------------------------------------------- why stale
def stale_lines(states: list[State], family: dict[str, str]) -> list[str]:
    """One line per cause of the stale cached products, counted, with the env families they
    are of (``mpac/envs/atari.py changed: 180 runs (atari 180)``); a damaged run is named in a
    line of its own. None where every cached product is current."""
    by_cause: dict[str, Counter] = defaultdict(Counter)
    damaged = []
    for s in states:
        if not (s.cached and s.cause):
            continue
        if s.cause.startswith("damaged: "):
            damaged.append(f"{s.folder}: {s.cause.removeprefix('damaged: ')}; planned again")
            continue
        for cause in s.cause.split("; "):
            by_cause[cause][family.get(s.folder, "")] += 1
    lines = []
    for cause, counts in sorted(by_cause.items(), key=lambda kv: (-sum(kv[1].values()), kv[0])):
        n = sum(counts.values())
        kinds = ", ".join(f"{k} {c}" for k, c in sorted(counts.items()) if k)
        runs = f"{n} {'run' if n == 1 else 'runs'}" + (f" ({kinds})" if kinds else "")
        lines.append(f"{cause}: {runs}")
    return [*lines, *damaged]
