"""Preferences, found by name.

Every module in this package that defines a :class:`Preference` subclass with a ``name`` is
registered under that name. Adding a preference is one module here and one config file in
``mpac/conf/preferences/``; nothing else changes.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Any

from omegaconf import OmegaConf

from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext


def _discover() -> dict[str, type[Preference]]:
    found: dict[str, type[Preference]] = {}
    for module_info in pkgutil.iter_modules(__path__):
        if module_info.name == "base":
            continue
        module = importlib.import_module(f"{__name__}.{module_info.name}")
        for obj in vars(module).values():
            if isinstance(obj, type) and issubclass(obj, Preference) and "name" in vars(obj):
                found[obj.name] = obj
    return found


REGISTRY: dict[str, type[Preference]] = _discover()


def preference_config(name: str, cfg: Any) -> PreferenceConfig:
    """Validate a preference's config against its schema (unknown keys, types, threshold >= 0)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown preference {name!r}; known: {', '.join(sorted(REGISTRY))}")
    schema = OmegaConf.structured(REGISTRY[name].Config)
    merged = OmegaConf.to_object(OmegaConf.merge(schema, cfg))
    merged.check()
    return merged


def build_preference(name: str, cfg: Any, ctx: PreferenceContext) -> Preference:
    return REGISTRY[name](preference_config(name, cfg), ctx)


__all__ = [
    "REGISTRY",
    "Preference",
    "PreferenceConfig",
    "PreferenceContext",
    "build_preference",
    "preference_config",
]
