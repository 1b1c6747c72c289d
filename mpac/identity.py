"""A run's identity: what decides its numbers, and nothing else.

A cached run counts as done only while its identity is the one this checkout computes for it.
The identity is a manifest (:func:`manifest`) of

- ``code``: every module the run's kind executes, each hashed by its syntax tree with docstrings
  dropped, so comments, docstrings and formatting change nothing. The modules are the import
  closure (:func:`closure`) of the kind's roots (:class:`Kind`): its entry point (``mpac.train``,
  ``mpac.expert`` or ``mpac.demos``), its learner (:mod:`mpac.learners`), its env family
  (:func:`mpac.envs.registry.family_module`) and the modules of the preferences it names. The
  closure follows every ``import`` statement, lazy ones inside functions included; what a config
  picks is imported by name through ``importlib`` and joins the roots instead, so a Pendulum run
  does not cover ``mpac/envs/atari.py`` and a run without GAIL does not cover its module.
- ``libraries``: the installed version of every third-party distribution that code imports
  (ale-py for ALE runs, Stable-Baselines3 for its peer's), except :data:`NOT_DECIDING`'s.
- ``configs``: the Hydra files the run composes (``conf/config.yaml``, its env, algo and
  preference files and the files their ``defaults`` name), each as parsed YAML less its
  ``precision`` (picked by machine, :func:`mpac.learner.pick_precision`).
- ``overrides``: the ``mpac.train`` overrides that pick and set them (never where a run writes,
  its threads, its precision or its logger), with a demonstration file's path replaced by the
  identity of the demonstrations (their expert's and recorder's).

``tests/test_identity.py`` runs every kind and fails where a module the run imported is missing
from its identity. Which cached runs a change makes stale thus follows from the code.
"""

from __future__ import annotations

import ast
import hashlib
import json
import re
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from mpac.envs.registry import family_module
from mpac.learners import learner_module

PACKAGE = Path(__file__).resolve().parent
ENTRIES = {"run": "mpac.train", "expert": "mpac.expert", "demos": "mpac.demos"}
EXPERT_FIXED = ("algo=a2c", "preferences=[]")  # mpac.expert.FIXED: what every expert composes
# Imported by a run, yet unable to change a number: left out, each with the reason.
NOT_DECIDING = {
    "tqdm": "draws the progress bar on stderr",
    "wandb": "an optional tracker; metrics.csv is written by the run itself",
    "tensorboard": "an optional tracker; metrics.csv is written by the run itself",
}
NOT_DECIDING_MODULES = {
    "mpac.identity": "computes this identity; a run asks it only which checkpoint it may resume",
}
# Overrides (and, for precision, config keys) that say where or how a run is executed, not
# what it computes; precision is picked by machine (mpac.learner.pick_precision)
NOT_IDENTITY_KEYS = ("run_dir", "threads", "device", "logger", "progress", "out", "precision")
IDENTITY_KEYS = ("kind", "code", "libraries", "configs", "overrides")
SHORT = 16  # hex digits of a digest


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:SHORT]


@dataclass(frozen=True)
class Kind:
    """What code a run executes: its entry point, learner, env family and preferences."""

    entry: str
    learner: str | None
    env: str
    preferences: tuple[str, ...] = ()

    @property
    def roots(self) -> tuple[str, ...]:
        return tuple(m for m in (self.entry, self.learner, self.env, *self.preferences) if m)



# ----------------------------------------------------------------------------- overrides
def preference_module(name: str) -> str:
    """:func:`mpac.preferences.preference_module`, without importing torch (as planning must)."""
    return f"mpac.preferences.{name}"


def parse_overrides(overrides: list[str]) -> dict[str, str]:
    """``key=value`` of each override, the last one of a key winning, as Hydra applies them."""
    values = {}
    for item in overrides:
        key, sep, value = item.partition("=")
        if sep:
            values[key.lstrip("+~")] = value
    return values


def _choices(overrides: list[str], package: Path) -> tuple[str, str, tuple[str, ...]]:
    """The env, algo and preferences the overrides pick (the config's defaults otherwise)."""
    given = parse_overrides(overrides)
    defaults = _group_defaults(package)
    env, algo = given.get("env", defaults["env"]), given.get("algo", defaults["algo"])
    if "preferences" in given:
        prefs = tuple(p for p in given["preferences"].strip("[]").split(",") if p.strip())
    else:
        prefs = tuple(_group_option("algo", algo, package).get("default_preferences", []))
    return env, algo, tuple(p.strip() for p in prefs)


def kind_of(entry: str, overrides: list[str], package: Path = PACKAGE) -> Kind:
    env, algo, prefs = _choices(overrides, package)
    option = _group_option("env", env, package)
    learner = None if entry == "demos" else learner_module("a2c" if entry == "expert" else algo)
    preferences = () if entry != "run" else tuple(sorted(preference_module(p) for p in prefs))
    return Kind(ENTRIES[entry], learner, family_module(option["kind"], option["id"]), preferences)


# ----------------------------------------------------------------------------- configs
def _yaml(path: Path) -> Any:
    return _parsed_yaml(path.read_text())


@cache
def _parsed_yaml(text: str) -> Any:
    return yaml.safe_load(text) or {}


def _group_files(group: str, name: str, package: Path) -> list[Path]:
    """A group option's file, after the files its ``defaults`` list names (same group)."""
    path = package / "conf" / group / f"{name}.yaml"
    files = []
    for parent in _yaml(path).get("defaults", []):
        if isinstance(parent, str) and parent != "_self_":
            files += _group_files(group, parent, package)
    return [*files, path]


def _group_option(group: str, name: str, package: Path) -> dict[str, Any]:
    merged: dict[str, Any] = {}
    for path in _group_files(group, name, package):
        merged.update({k: v for k, v in _yaml(path).items() if k != "defaults"})
    return merged


def _group_defaults(package: Path) -> dict[str, str]:
    chosen = {}
    for item in _yaml(package / "conf" / "config.yaml").get("defaults", []):
        if isinstance(item, dict):
            chosen.update({k: v for k, v in item.items() if isinstance(v, str)})
    return chosen


def composed_configs(overrides: list[str], package: Path = PACKAGE) -> list[Path]:
    """The config files a run with these overrides composes."""
    env, algo, prefs = _choices(overrides, package)
    files = [package / "conf" / "config.yaml", *_group_files("env", env, package)]
    files += _group_files("algo", algo, package)
    for pref in prefs:
        files += _group_files("preferences", pref, package)
    return list(dict.fromkeys(files))


def config_digest(path: Path) -> str:
    """A config file as parsed YAML, less its ``precision``: comments, layout and key order
    change nothing."""
    data = _yaml(path)
    if isinstance(data, dict):
        data = {k: v for k, v in data.items() if k != "precision"}
    return _digest(json.dumps(data, sort_keys=True).encode())


# ----------------------------------------------------------------------------- code
def _drop_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        scopes = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)
        if isinstance(node, scopes) and node.body:
            first = node.body[0]
            if (
                isinstance(first, ast.Expr)
                and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)
            ):
                node.body = node.body[1:] or [ast.Pass()]
    return tree


@cache
def _parsed(path: Path, source: bytes) -> tuple[str, tuple[str, ...]]:
    """(digest of the syntax tree without docstrings, every module name it imports)."""
    tree = ast.parse(source)
    names: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            names.append(_absolute(path, node))
            names += [
                f"{names[-1]}.{alias.name}" for alias in node.names if node.module != "__future__"
            ]
    digest = _digest(ast.dump(_drop_docstrings(tree), include_attributes=False).encode())
    return digest, tuple(names)


def _absolute(path: Path, node: ast.ImportFrom) -> str:
    """The absolute module of ``from ... import``, relative imports resolved against ``path``."""
    if not node.level:
        return node.module or ""
    parts = _module_name(path).split(".")
    package = parts if path.name == "__init__.py" else parts[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join([*base, *([node.module] if node.module else [])])


def _module_name(path: Path) -> str:
    parts = list(path.with_suffix("").parts)
    start = len(parts) - 1 - parts[::-1].index("mpac")
    parts = parts[start:]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_file(name: str, package: Path = PACKAGE) -> Path | None:
    """The file of module ``mpac.<...>`` in ``package``, or None where it is no module."""
    parts = name.split(".")[1:]
    if not parts:
        return package / "__init__.py"
    for path in (
        package.joinpath(*parts, "__init__.py"),
        package.joinpath(*parts[:-1], f"{parts[-1]}.py"),
    ):
        if path.is_file():
            return path
    return None


def closure(roots: tuple[str, ...], package: Path = PACKAGE) -> tuple[dict[str, Path], set[str]]:
    """``({module: file}, {third-party top-level names})`` that the roots import, transitively."""
    modules: dict[str, Path] = {}
    external: set[str] = set()
    stack = list(roots)
    while stack:
        name = stack.pop()
        top = name.partition(".")[0]
        if top != "mpac":
            if top and top not in sys.stdlib_module_names and top != "__future__":
                external.add(top)
            continue
        if name in modules or name in NOT_DECIDING_MODULES:
            continue
        path = module_file(name, package)
        if path is None:  # `from mpac.envs import VectorEnv`: a name, not a module
            continue
        modules[name] = path
        parts = name.split(".")
        stack += [".".join(parts[:i]) for i in range(1, len(parts))]  # parents run first
        stack += _parsed(path, path.read_bytes())[1]
    return modules, external


def code_digest(path: Path) -> str:
    return _parsed(path, path.read_bytes())[0]


# ----------------------------------------------------------------------------- libraries
@cache
def _distributions() -> dict[str, list[str]]:
    return metadata.packages_distributions()


@cache
def library_version(distribution: str) -> str:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "absent"


def libraries(external: set[str]) -> dict[str, str]:
    """The installed version of each distribution that provides one of these imports."""
    versions = {}
    for top in sorted(external):
        for dist in _distributions().get(top, [top]):
            name = re.sub(r"[-_.]+", "-", dist).lower()  # PEP 503: stable_baselines3 as pip says
            if name not in NOT_DECIDING:
                versions[name] = library_version(dist)
    return versions


# ----------------------------------------------------------------------------- manifests
def _rel(path: Path, package: Path) -> str:
    return "mpac/" + path.relative_to(package).as_posix()


def _identity_overrides(overrides: list[str], reads: dict[str, str]) -> list[str]:
    kept = []
    for item in overrides:
        key = item.partition("=")[0].lstrip("+~")
        if key in NOT_IDENTITY_KEYS:
            continue
        if key in reads:  # a file the product reads: what it is, not where
            item = f"{key}=<{reads[key]}>"
        kept.append(item)
    return kept


def kind_parts(kind: Kind, package: Path = PACKAGE) -> tuple[dict[str, str], dict[str, str]]:
    """``(code, libraries)`` of a kind: each module it executes with its digest, and the
    version of each library those modules import."""
    modules, external = closure(kind.roots, package)
    code = {_rel(p, package): code_digest(p) for p in sorted(modules.values())}
    return code, libraries(external)


def manifest(
    entry: str,
    overrides: list[str],
    reads: dict[str, str] | None = None,
    package: Path = PACKAGE,
    parts: Callable[[Kind], tuple[dict[str, str], dict[str, str]]] | None = None,
) -> dict[str, Any]:
    """The identity of a run (``entry="run"``), an expert or a demonstration file made with
    ``overrides``. ``reads``: the identity of each file an override names (``demos``: the
    demonstrations a run reads, ``policy``: the expert that demonstrations are recorded from).
    ``parts``: :func:`kind_parts` of a kind, where a caller keeps them (a planner computes them
    once per kind, not once per run)."""
    if entry == "expert":
        overrides = [*EXPERT_FIXED, *overrides]
    kind = kind_of(entry, overrides, package)
    code, libs = parts(kind) if parts is not None else kind_parts(kind, package)
    data: dict[str, Any] = {
        "kind": asdict(kind),
        "code": code,
        "libraries": libs,
        "configs": {
            _rel(p, package): config_digest(p) for p in composed_configs(overrides, package)
        },
        "overrides": _identity_overrides(overrides, reads or {}),
    }
    data["identity"] = identity_of(data)
    return data


def identity_of(data: dict[str, Any]) -> str:
    return _digest(json.dumps({k: data[k] for k in IDENTITY_KEYS}, sort_keys=True).encode())


def code_identity(kind: Kind, package: Path = PACKAGE) -> str:
    """The identity of what a kind executes (its code and libraries), for a run to record and
    to refuse a checkpoint of other code."""
    return _digest(json.dumps([asdict(kind), *kind_parts(kind, package)], sort_keys=True).encode())


def run_kind(cfg: Any, entry: str = "run") -> Kind:
    """The kind of a composed run config (what :func:`kind_of` reads from overrides)."""
    learner = learner_module("a2c" if entry == "expert" else cfg.algo.name)
    prefs = tuple(sorted(preference_module(p) for p in cfg.preferences))
    return Kind(ENTRIES[entry], learner, family_module(cfg.env.kind, cfg.env.id), prefs)


# ----------------------------------------------------------------------------- why stale
def causes(made: dict[str, Any] | None, expected: dict[str, Any]) -> list[str]:
    """What differs between the identity a run was made with and the one expected, one short
    phrase each (``mpac/envs/atari.py changed``, ``ale-py 0.12.1 -> 0.12.2``)."""
    if made is None:
        return ["not made yet"]
    if "code" not in made:
        return [made.get("why", "made under another identity scheme")]
    found = []
    for part, what in (("code", "changed"), ("configs", "changed")):
        old, new = made.get(part, {}), expected[part]
        found += [f"{f} {what}" for f in sorted(set(old) | set(new)) if old.get(f) != new.get(f)]
    old_libs, new_libs = made.get("libraries", {}), expected["libraries"]
    found += [
        f"{lib} {old_libs.get(lib, 'absent')} -> {new_libs.get(lib, 'absent')}"
        for lib in sorted(set(old_libs) | set(new_libs))
        if old_libs.get(lib) != new_libs.get(lib)
    ]
    if made.get("overrides") != expected["overrides"]:
        found.append("its overrides changed")
    if made.get("kind") != expected["kind"] and not found:
        found.append("its kind changed")
    return found or ["made under another identity"]


MARKER_RE = re.compile(r"^identity-([0-9a-f]{16})(\.remade)?\.json$")
