"""Sweeps: the declarative description of every artefact, and the cells it needs.

A sweep file (``sweeps/<artefact>.yaml``) names its envs, its variants (algo, preferences,
overrides) and its seeds at each scale. A *cell* is one training run, ``(env, variant id,
seed)``, and lives in :func:`mpac.plan.layout.run_dir`. A variant used by two artefacts (A2C on
pendulum serves Figs. 1a and 1b) has one id and so one directory: it runs once.
:func:`load_sweeps` refuses sweeps that would make that ambiguous (one id defined two ways, two
ids defined the same way) and any name that its registry does not know: envs and algos are the
files of ``mpac/conf/env/`` and ``mpac/conf/algo/``, preferences :data:`mpac.preferences.REGISTRY`
(both read through :func:`mpac.plan.registry.registry`, which spares planning torch). A sweep that
uses a new preference therefore needs no edit anywhere else.

Budgets have one home, the env configs (``mpac/conf/env/*.yaml``, ``budgets.<scale>``), and a
sweep only names a scale. Not the sweeps, because a bare ``python -m mpac.train env=pong
scale=small`` reads its budget from the env config, and that config (``env.budgets`` included) is
part of every run's ``config_hash``: a second copy in the sweeps could only agree with it or be
wrong. The planner still passes the budget to ``mpac.train`` explicitly (``budget.*=``), so a
job's command line (its rerun trigger) says what it trains.

The paper's sweeps are ``sweeps/*.yaml``; a user's own are ``sweeps/user/*.yaml``
(:attr:`Sweep.paper` is False). Both share the variant ids and the demonstration sources; a user
sweep gets its own table or figure under ``results/<scale>/`` and never enters ``paper/``. With
``keep_broken``, :func:`load_sweeps` sets a sweep that cannot be run aside (:attr:`Plan.broken`)
instead of refusing the whole plan, so that one broken sweep breaks only its own targets.

``sweeps/demonstrations.yaml`` is not an artefact: it says how the expert and the demonstration
file of each env that needs one are made (expert seed, where the expert trains longer than the
env's budget, demonstration size), per scale. Which variants need one is the preferences' own
say (:attr:`mpac.preferences.Preference.needs_demonstrations`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from mpac.conf import group_names, group_option
from mpac.plan.layout import run_dir
from mpac.plan.registry import registry

SCALES = ("smoke", "small", "medium", "paper")  # mpac.config.Scale
REPRODUCTION = "reproduction"  # the workflow's default scale: each sweep at its own reproduce_at
BUDGET_KEYS = ("epochs", "steps_per_epoch", "eval_episodes", "eval_max_steps")
ARTEFACT_KINDS = ("table", "curves", "lambdas", "robustness")
FIGURE_KINDS = ("curves", "lambdas")  # the kinds drawn as a figure (.pdf, .png)
DEMOS_FILE = "demonstrations.yaml"
USER_DIR = "user"  # sweeps/user/: a user's own sweeps, kept out of the paper's report


class SweepError(ValueError):
    """A sweep file that cannot be run as written; the message names the file and the problem."""


@dataclass(frozen=True)
class Variant:
    """What a run trains: its identity is (algo, preferences, overrides); the label is for plots."""

    id: str
    label: str
    algo: str
    preferences: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()

    @property
    def identity(self) -> tuple[str, tuple[str, ...], tuple[str, ...]]:
        """Two variants with equal identities are the same run (preference order aside)."""
        return (self.algo, tuple(sorted(self.preferences)), tuple(sorted(self.overrides)))

    @property
    def needs_demos(self) -> bool:
        return any(registry().needs_demonstrations[p] for p in self.preferences)


@dataclass(frozen=True)
class Cell:
    """One training run of the workflow."""

    env: str
    variant: Variant
    seed: int

    def run_dir(self, results: str | Path, scale: str) -> Path:
        return Path(run_dir(results, scale, self.env, self.variant.id, self.seed))


@dataclass(frozen=True)
class Sweep:
    """One artefact: which cells it is made of and at what budget."""

    artefact: str
    title: str
    kind: str
    envs: tuple[str, ...]
    variants: tuple[Variant, ...]
    seeds: dict[str, tuple[int, ...]]
    budgets: dict[str, dict[str, int]]  # per scale, its envs' (one budget: the artefact says it)
    reproduce_at: str = "small"  # the scale the committed reproduction (paper/) uses
    path: Path = field(default=Path(), compare=False)
    beside: tuple[str, ...] = ()  # tables whose rows follow this table's, at their own scale
    paper: bool = True  # one of the paper's (sweeps/), not a user's (sweeps/user/)

    def cells(self, scale: str, seeds: Iterable[int] | None = None) -> list[Cell]:
        chosen = self.seeds[scale] if seeds is None else tuple(seeds)
        return [Cell(e, v, s) for e in self.envs for v in self.variants for s in chosen]

    def variant(self, variant_id: str) -> Variant:
        for v in self.variants:
            if v.id == variant_id:
                return v
        raise KeyError(variant_id)


@dataclass(frozen=True)
class DemoSource:
    """How one env's demonstrations are made: an A2C expert, then a recording of it."""

    env: str
    expert_seed: int
    expert_budgets: dict[str, dict[str, int]]
    expert_overrides: tuple[str, ...]
    demo_seed: int
    demo_size: dict[str, dict[str, int]]  # per scale: {"transitions": n} or {"episodes": n}


def parse_seeds(value: Any) -> tuple[int, ...]:
    """Seeds from config or YAML: ``3``, ``[0, 1]``, ``"0-9"``, ``"0,2,5-7"``; sorted, unique."""
    if isinstance(value, bool):
        raise SweepError(f"seeds: expected integers, got {value!r}")
    max_seed = registry().max_seed
    if isinstance(value, int):
        items: list[int] = [value]
    elif isinstance(value, list | tuple):
        items = []
        for item in value:
            items += parse_seeds(item)
    elif isinstance(value, str) and re.fullmatch(
        r"\s*\d+(\s*-\s*\d+)?(\s*,\s*\d+(\s*-\s*\d+)?)*\s*", value
    ):
        items = []
        for part in value.split(","):
            lo, _, hi = part.strip().partition("-")
            first, last = int(lo), int(hi or lo)
            if last < first:
                raise SweepError(f"seeds: range {part.strip()!r} runs backwards")
            if last > max_seed:  # before the range is built: 0-10000000000 would not end
                raise SweepError(f"seeds must be in 0..{max_seed}, got {value!r}")
            items += range(first, last + 1)
    else:
        raise SweepError(f"seeds: expected an int, a list or a range like '0-9', got {value!r}")
    if any(not 0 <= s <= max_seed for s in items):  # mpac.train refuses the others
        raise SweepError(f"seeds must be in 0..{max_seed}, got {value!r}")
    if not items:
        raise SweepError("seeds: the selection is empty")
    return tuple(sorted(set(items)))


@cache
def _validator(schema_path: Path):
    import jsonschema

    schema = yaml.safe_load(schema_path.read_text())
    return jsonschema.validators.validator_for(schema)(schema)


def _schema_check(data: Any, path: Path) -> None:
    """Validate against ``workflow/schemas/sweep.schema.yaml`` when it is beside the sweeps."""
    root = path.parent.parent.parent if path.parent.name == USER_DIR else path.parent.parent
    schema_path = root / "workflow" / "schemas" / "sweep.schema.yaml"
    if path.name == DEMOS_FILE:
        schema_path = schema_path.with_name("demonstrations.schema.yaml")
    if not schema_path.exists():
        return
    from jsonschema.exceptions import best_match

    error = best_match(_validator(schema_path.resolve()).iter_errors(data))
    if error is not None:
        where = "/".join(str(p) for p in error.absolute_path) or "(top level)"
        raise SweepError(f"{path}: {where}: {error.message}")


def env_budgets(env: str) -> dict[str, dict[str, int]]:
    """An env's budget at each scale, from its config (``mpac/conf/env/<env>.yaml``)."""
    budgets = group_option("env", env)["budgets"]
    return {scale: {k: int(budgets[scale][k]) for k in BUDGET_KEYS} for scale in SCALES}


def _known(path: Path, what: str, name: str, known: Iterable[str], where: str) -> None:
    if name not in known:
        raise SweepError(
            f"{path}: unknown {what} {name!r} (known: {', '.join(sorted(known))}; {where})"
        )


def _sweep_budgets(envs: tuple[str, ...], path: Path) -> dict[str, dict[str, int]]:
    """The one budget per scale of an artefact's envs, which a table or figure prints."""
    budgets = {env: env_budgets(env) for env in envs}
    first = envs[0]
    for env in envs[1:]:
        for scale in SCALES:
            if budgets[env][scale] != budgets[first][scale]:
                raise SweepError(
                    f"{path}: envs {first} and {env} have different budgets at scale {scale} "
                    "(mpac/conf/env/); an artefact is made at one budget"
                )
    return budgets[first]


def read_yaml(path: Path) -> dict[str, Any]:
    """A sweep file's mapping; SweepError, in one line naming the file and where, for a file that
    cannot be read or parsed or holds no mapping."""
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.MarkedYAMLError as error:

        def at(mark: yaml.Mark | None) -> str:
            return f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""

        # the context is where the broken construct began (an unclosed '['), the problem where
        # the parser gave up
        parts = [f"{text}{at(mark)}" for text, mark in ((error.context, error.context_mark),
                 (error.problem, error.problem_mark)) if text]  # fmt: skip
        raise SweepError(f"{path}: not valid YAML: {': '.join(parts)}") from None
    except (yaml.YAMLError, OSError, UnicodeDecodeError) as error:
        raise SweepError(f"{path}: cannot be read: {str(error).splitlines()[0]}") from None
    if data is None:
        raise SweepError(f"{path}: is empty")
    if not isinstance(data, dict):
        raise SweepError(f"{path}: holds a {type(data).__name__}, not a mapping of keys")
    return data


def load_sweep(path: str | Path) -> Sweep:
    """Read and check one artefact's sweep file."""
    path = Path(path)
    data = read_yaml(path)
    _schema_check(data, path)
    if data["artefact"] != path.stem:
        raise SweepError(f"{path}: artefact {data['artefact']!r} must match the file name")
    envs = tuple(data["envs"])
    for env in envs:
        _known(path, "env", env, group_names("env"), "mpac/conf/env/")
    variants = []
    for raw in data["variants"]:
        variant = Variant(
            id=raw["id"],
            label=raw.get("label", raw["id"]),
            algo=raw["algo"],
            preferences=tuple(raw.get("preferences", [])),
            overrides=tuple(raw.get("overrides", [])),
        )
        known = registry()
        _known(path, "algo", variant.algo, known.algos, "mpac/conf/algo/")
        for name in variant.preferences:
            _known(path, "preference", name, known.needs_demonstrations, "mpac/preferences/")
        if variant.algo in known.no_preferences and variant.preferences:
            raise SweepError(
                f"{path}: variant {variant.id}: algo {variant.algo} takes no preferences"
            )
        if variant.algo == "mpac" and not variant.preferences:
            raise SweepError(f"{path}: variant {variant.id}: algo mpac needs preferences")
        variants.append(variant)
    ids = [v.id for v in variants]
    twice = sorted({i for i in ids if ids.count(i) > 1})
    if twice:
        raise SweepError(f"{path}: variant {twice[0]!r} is named twice")
    if len(set(envs)) != len(envs):
        raise SweepError(f"{path}: an env is named twice in {list(envs)}")
    seeds_raw = data["seeds"]
    seeds = {
        scale: parse_seeds(seeds_raw[scale] if isinstance(seeds_raw, dict) else seeds_raw)
        for scale in SCALES
    }
    return Sweep(
        artefact=data["artefact"],
        title=data["title"],
        kind=data["kind"],
        envs=envs,
        variants=tuple(variants),
        seeds=seeds,
        budgets=_sweep_budgets(envs, path),
        reproduce_at=data.get("reproduce_at", "small"),
        path=path,
        beside=tuple(data.get("beside", ())),
        paper=path.parent.name != USER_DIR,
    )


def _expert_budgets(env: str, longer: dict) -> dict[str, dict[str, int]]:
    """The env's budgets, with the keys the expert changes at some scale (it may train longer)."""
    return {
        scale: {**budget, **longer.get(scale, {})} for scale, budget in env_budgets(env).items()
    }


def load_demo_sources(path: str | Path) -> dict[str, DemoSource]:
    path = Path(path)
    data = read_yaml(path)
    _schema_check(data, path)
    sources = {}
    for env, raw in data["envs"].items():
        size = {}
        for scale in SCALES:
            if scale not in raw["demos"]["size"]:
                raise SweepError(f"{path}: {env}.demos.size has no entry for scale {scale}")
            size[scale] = dict(raw["demos"]["size"][scale])
        sources[env] = DemoSource(
            env=env,
            expert_seed=int(raw["expert"]["seed"]),
            expert_budgets=_expert_budgets(env, raw["expert"].get("budgets", {})),
            expert_overrides=tuple(raw["expert"].get("overrides", [])),
            demo_seed=int(raw["demos"]["seed"]),
            demo_size=size,
        )
    return sources


@dataclass(frozen=True)
class Plan:
    """Every sweep, checked against the others, and the demonstration sources they need."""

    sweeps: dict[str, Sweep]
    demo_sources: dict[str, DemoSource]
    broken: dict[str, str] = field(default_factory=dict)  # artefact -> why it cannot be run

    @property
    def paper_sweeps(self) -> dict[str, Sweep]:
        """The paper's sweeps: what ``all`` and the reproduction report are made of."""
        return {name: s for name, s in self.sweeps.items() if s.paper}

    def without(self, broken: dict[str, str]) -> Plan:
        """This plan less the sweeps of ``broken``, which join :attr:`broken`."""
        kept = {name: s for name, s in self.sweeps.items() if name not in broken}
        return Plan(kept, self.demo_sources, {**self.broken, **broken})

    def cells(
        self, scale: str, seeds: Iterable[int] | None = None, artefacts: Iterable[str] | None = None
    ) -> list[Cell]:
        """The distinct cells of the given artefacts (all by default), in a stable order."""
        chosen = self.sweeps if artefacts is None else {a: self.sweeps[a] for a in artefacts}
        seen: dict[tuple[str, str, int], Cell] = {}
        for sweep in chosen.values():
            for cell in sweep.cells(scale, seeds):
                seen.setdefault((cell.env, cell.variant.id, cell.seed), cell)
        return list(seen.values())

    def budget(self, env: str, scale: str) -> dict[str, int]:
        return env_budgets(env)[scale]

    def scale_of(self, artefact: str, scale: str) -> str:
        """The scale ``artefact`` is made at: ``scale``, or for REPRODUCTION its reproduce_at."""
        return self.sweeps[artefact].reproduce_at if scale == REPRODUCTION else scale

    def variant(self, variant_id: str) -> Variant:
        for sweep in self.sweeps.values():
            for v in sweep.variants:
                if v.id == variant_id:
                    return v
        raise KeyError(f"no sweep defines variant {variant_id!r}")

    def demo_envs(self) -> list[str]:
        """Envs that some variant runs with demonstrations."""
        return sorted(
            {e for s in self.sweeps.values() for e in s.envs for v in s.variants if v.needs_demos}
        )


def check_consistent(sweeps: dict[str, Sweep]) -> None:
    """One id, one definition; one definition, one id."""
    by_id: dict[str, tuple[Variant, str]] = {}
    by_identity: dict[tuple, tuple[Variant, str]] = {}
    for name, sweep in sweeps.items():
        _check_against(name, sweep, by_id, by_identity)


def _check_against(name: str, sweep: Sweep, by_id: dict, by_identity: dict) -> None:
    """Check ``sweep`` against the variants seen so far; only if it passes, add its own."""
    ids, identities = dict(by_id), dict(by_identity)
    for v in sweep.variants:
        if v.id in ids and ids[v.id][0].identity != v.identity:
            raise SweepError(
                f"variant {v.id!r} is defined differently in {ids[v.id][1]} and {name}"
            )
        if v.identity in identities and identities[v.identity][0].id != v.id:
            other, where = identities[v.identity]
            raise SweepError(
                f"variants {other.id!r} ({where}) and {v.id!r} ({name}) are the "
                f"same run; give them one id so that it runs once"
            )
        ids.setdefault(v.id, (v, name))
        identities.setdefault(v.identity, (v, name))
    by_id.update(ids)
    by_identity.update(identities)


def sweep_files(directory: str | Path, user: bool = False) -> list[Path]:
    """The sweep files of ``directory``: its ``*.yaml`` but ``demonstrations.yaml``, then, with
    ``user``, those of ``directory/user/``."""
    directory = Path(directory)
    paths = [p for p in sorted(directory.glob("*.yaml")) if p.name != DEMOS_FILE]
    if user:
        paths += sorted((directory / USER_DIR).glob("*.yaml"))
    return paths


def load_sweeps(
    directory: str | Path = "sweeps", user: bool = False, keep_broken: bool = False
) -> Plan:
    """Every ``<artefact>.yaml`` in ``directory`` plus its ``demonstrations.yaml``, checked.

    ``user`` adds the user's sweeps of ``directory/user/``. ``keep_broken`` sets a sweep that
    cannot be run aside in :attr:`Plan.broken` (with the one-line reason) instead of raising;
    the paper's sweeps are checked first, so a user sweep never breaks one of them.
    """
    directory = Path(directory)
    paths = sweep_files(directory, user)
    if not paths:
        raise SweepError(f"no sweep files in {directory}")
    demos_path = directory / DEMOS_FILE
    sources = load_demo_sources(demos_path) if demos_path.exists() else {}
    sweeps: dict[str, Sweep] = {}
    broken: dict[str, str] = {}
    by_id: dict = {}
    by_identity: dict = {}
    for path in paths:
        try:
            if path.stem in sweeps or path.stem in broken:
                raise SweepError(f"{path}: artefact {path.stem!r} is already a sweep's name")
            sweep = load_sweep(path)
            _check_against(path.stem, sweep, by_id, by_identity)
            lacking = sorted(
                {e for e in sweep.envs for v in sweep.variants if v.needs_demos} - set(sources)
            )
            if lacking:
                raise SweepError(
                    f"{demos_path}: no demonstration source for env {', '.join(lacking)}, "
                    "which a variant with a preference that needs demonstrations runs on"
                )
        except SweepError as error:
            if not keep_broken:
                raise
            # a user sweep named like another keeps its folder in the key (no target of its own)
            key = path.stem if path.stem not in sweeps else f"{path.parent.name}/{path.stem}"
            broken[key] = str(error)
            continue
        sweeps[path.stem] = sweep
    for name, sweep in sweeps.items():  # beside: tables, each a sweep of its own
        for other in sweep.beside:
            kind = sweeps[other].kind if other in sweeps else None
            if sweep.kind != "table" or kind != "table":
                problem = (f"{sweep.path}: beside: {other!r} must be a table sweep beside a table"
                           f" (this is {sweep.kind}, {other!r} is {kind or 'not a sweep'})")
                if not keep_broken:
                    raise SweepError(problem)
                broken[name] = problem
    return Plan({k: v for k, v in sweeps.items() if k not in broken}, sources, broken)


def budget_overrides(budget: dict[str, int]) -> list[str]:
    return [f"budget.{k}={budget[k]}" for k in BUDGET_KEYS]


def train_overrides(
    cell: Cell, scale: str, budget: dict[str, int], demos: str | Path | None = None
) -> list[str]:
    """The ``mpac.train`` overrides that determine a cell's result (not where it is written)."""
    v = cell.variant
    args = [
        f"env={cell.env}",
        f"algo={v.algo}",
        f"preferences=[{','.join(v.preferences)}]",
        f"seed={cell.seed}",
        f"scale={scale}",
        *budget_overrides(budget),
        *v.overrides,
    ]
    if v.needs_demos:
        if demos is None:
            raise SweepError(f"variant {v.id} needs a demonstration file")
        args.append(f"demos={demos}")
    return args


def describe_budget(budget: dict[str, int], num_envs: int | None = None) -> str:
    """One line for a table or figure: what a run was given."""
    steps = budget["epochs"] * budget["steps_per_epoch"]
    text = f"{budget['epochs']} epochs x {budget['steps_per_epoch']} steps"
    if num_envs:
        text += f" x {num_envs} envs = {_human(steps * num_envs)} env steps"
    return (
        text + f"; eval {budget['eval_episodes']} episodes (cap {budget['eval_max_steps']} steps)"
    )


def _human(n: int) -> str:
    for unit, size in (("M", 1_000_000), ("k", 1_000)):
        if n >= size:
            value = n / size
            return f"{value:.3g}{unit}"
    return str(n)
