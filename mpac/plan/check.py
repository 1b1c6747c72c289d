"""Plan-time checks: the workflow's config, and every variant's full config before anything runs.

``check_config`` turns a bad ``--config`` into one line (with "did you mean" for an unknown key).
``check_variants`` composes each variant's config on each of its envs as ``mpac.train`` would
(:func:`mpac.config.compose_config` with the overrides :func:`mpac.plan.sweeps.train_overrides`
gives), so a misspelt override (``preferences.conserv.eta``) refuses the sweep at planning,
before Snakemake deletes or runs anything. It also warns where a threshold cannot bind.

Composing takes about half a second per variant and env (two Hydra composes; on a 2-core AMD
EPYC the 64 of a plan at one scale took 32 CPU s), so the verdicts are cached
(:func:`variant_checks_file`) keyed by what decides them: the overrides, the code key
(which covers ``mpac/conf/``, ``mpac/config.py`` and the libraries) and this module's own
source. The cache is per user, not per checkout: a plan on an unchanged checkout composes
nothing, and neither does the first plan of a fresh clone of code already checked.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from mpac.errors import ConfigError
from mpac.plan.sweeps import Cell, Plan, SweepError, parse_seeds, sweep_files, train_overrides
from mpac.plan.usercache import cache_file as user_cache_file
from mpac.plan.usercache import code_key, read_versions, write_versions

PLACEHOLDER_DEMOS = "demos.npz"  # composing reads no file; the path's value is not checked here
_SOURCE = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]  # this module's rules


def check_config(config: dict[str, Any], schema: dict[str, Any]) -> str | None:
    """One line saying what is wrong with the workflow's config, or None.

    ``config`` holds the values as Snakemake's ``--config`` parser gives them (``key=`` is None,
    ``key=[a,b]`` a list of strings). The schema's own validation stays the full check; this
    says in one line what a person is likely to get wrong, and falls back on the schema's first
    complaint for the rest.
    """
    known = schema["properties"]
    for key in config:
        if key not in known:
            names = list(known)
            return f"--config {key}: unknown key (known: {', '.join(names)}){_hint(key, names)}"
    for key, value in config.items():
        problem = _value_problem(key, value, known[key])
        if problem:
            return f"--config {key}={_shown(value)}: {problem}"
    import jsonschema

    error = jsonschema.exceptions.best_match(
        jsonschema.validators.validator_for(schema)(schema).iter_errors(config)
    )
    if error is not None:  # its absolute path starts at the key (a oneOf's own path does not)
        key = error.absolute_path[0] if error.absolute_path else None
        where = f"{key}={_shown(config[key])}" if key in config else "config"
        return f"--config {where}: {error.message}"
    return None


def _value_problem(key: str, value: Any, spec: dict[str, Any]) -> str | None:
    """What is wrong with one config value, or None (the schema may still refuse it)."""
    if key == "seeds":
        if value is None:
            return None
        try:
            parse_seeds(value)
        except SweepError as error:
            return str(error).removeprefix("seeds: ")
        return None
    if key == "logger":  # one name or a list of them, each known, none twice
        names = spec["oneOf"][0]["enum"]
        given = value if isinstance(value, list) else [value]
        for name in given:
            if name not in names:
                return f"expected one of {', '.join(names)}, or a list of them{_hint(name, names)}"
        if not given:
            return f"expected one of {', '.join(names)}, or a list of them"
        if len(set(given)) < len(given):
            return "a logger is named twice"
        return None
    if "enum" in spec and value not in spec["enum"]:
        return f"expected one of {', '.join(spec['enum'])}{_hint(value, spec['enum'])}"
    if spec.get("type") == "integer" and (
        not isinstance(value, int) or isinstance(value, bool) or value < spec.get("minimum", 0)
    ):
        return f"expected an integer >= {spec.get('minimum', 0)}"
    if spec.get("type") == "string":  # the results and sweeps folders
        if value is None or value == "":
            return "expected a path"
        if not isinstance(value, str):
            return "expected a string"
        if key == "sweeps" and not sweep_files(value, user=True):  # as the Snakefile loads them
            return "no sweep files (*.yaml) there"
    return None


def _hint(value: Any, choices: list[str]) -> str:
    """The "; did you mean x?" of a near miss (case aside), else an empty string."""
    lower = {choice.lower(): choice for choice in choices}
    close = difflib.get_close_matches(str(value).lower(), lower, n=1, cutoff=0.5)
    return f"; did you mean {lower[close[0]]}?" if close else ""


def _shown(value: Any) -> str:
    """A config value as it was typed: ``key=`` for none, ``[a,b]`` for a list."""
    if value is None:
        return ""
    if isinstance(value, list):
        return "[" + ",".join(_shown(item) for item in value) + "]"
    return str(value)


def variant_checks_file() -> Path:
    """``variant-checks.json`` in the per-user cache (:func:`mpac.plan.usercache.cache_file`): one
    file for every checkout of this user (the keys say which code a verdict is of, so clones and
    copies share it)."""
    return user_cache_file("variant-checks.json")


def _key(overrides: list[str]) -> str:
    text = json.dumps([_SOURCE, overrides])
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _action_count(cfg: Any) -> int:
    """How many discrete actions the env has (Pendulum's are torque bins)."""
    if cfg.env.get("torque_bins") is not None:
        return int(cfg.env.torque_bins)
    import gymnasium

    with _quiet():  # ALE prints its banner from C++ when it loads a game
        if str(cfg.env.id).startswith("ALE/"):
            import ale_py

            gymnasium.register_envs(ale_py)
        env = gymnasium.make(str(cfg.env.id))
        n = int(env.action_space.n)
        env.close()
    return n


@contextmanager
def _quiet() -> Iterator[None]:
    """Silence file descriptors 1 and 2 (output of native code too): a plan prints only lines."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


def _compose(overrides: list[str]) -> dict[str, Any]:
    """The verdict on one variant's overrides: an error line, and the warnings."""
    from mpac.config import compose_config

    try:
        cfg = compose_config([*overrides, "run_dir=plan-check"])
    except ConfigError as error:
        return {"error": str(error), "warnings": []}
    warnings = []
    bound = entropy_bound(cfg)
    if bound is not None and bound[0] >= math.log(bound[1]):
        threshold, n = bound
        warnings.append(
            f"entropy threshold {threshold:g} >= log {n} = {math.log(n):.2f}, the largest "
            f"KL to uniform on {cfg.env.name}'s {n} actions: the constraint cannot bind"
        )
    return {"error": None, "warnings": warnings}


def entropy_bound(cfg: Any) -> tuple[float, int] | None:
    """``(threshold, action count)`` of a composed config with the entropy preference, else None.

    The entropy preference bounds KL(pi || uniform) = log|A| - H(pi) <= log|A|, so a threshold at
    or above log|A| can never bind (the report says so beside the claims it touches).
    """
    if "entropy" not in (cfg.preferences or {}):
        return None
    return float(cfg.preferences.entropy.threshold), _action_count(cfg)


def check_variants(
    plan: Plan, scale_of: Callable[[str], str], cache_file: str | Path | None = None
) -> tuple[dict[str, str], list[str]]:
    """``({artefact: one-line error}, [warning lines])`` over every sweep of ``plan``.

    ``scale_of(artefact)`` is the scale the workflow makes it at (budgets differ, keys do not).
    The verdicts are cached in ``cache_file`` (default: :func:`variant_checks_file`).
    """
    cache_file = Path(cache_file) if cache_file is not None else variant_checks_file()
    version = code_key()
    stored = read_versions(cache_file)
    cache = stored.get(version, {})
    errors: dict[str, str] = {}
    warnings: list[str] = []
    new: dict[str, dict] = {}
    for name, sweep in plan.sweeps.items():
        scale = scale_of(name)
        for env in sweep.envs:
            for variant in sweep.variants:
                demos = PLACEHOLDER_DEMOS if variant.needs_demos else None
                cell = Cell(env, variant, sweep.seeds[scale][0])
                overrides = train_overrides(cell, scale, plan.budget(env, scale), demos)
                key = _key(overrides)
                verdict = cache.get(key) or new.get(key)
                if verdict is None:
                    verdict = new[key] = _compose(overrides)
                where = f"{sweep.path}: variant {variant.id} on {env}"
                if verdict["error"] and name not in errors:
                    errors[name] = f"{where}: {verdict['error']}"
                warnings += [f"{where}: {w}" for w in verdict["warnings"]]
    if new:
        stored = read_versions(cache_file)  # again: another plan may have written since
        stored[version] = {**stored.get(version, {}), **cache, **new}
        write_versions(cache_file, stored, version)
    return errors, sorted(set(warnings))
