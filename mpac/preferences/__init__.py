"""Preferences, found by name.

A preference named ``<name>`` is the :class:`Preference` subclass of that name in the module
``mpac/preferences/<name>.py``. Adding a preference is one module here and one config file in
``mpac/conf/preferences/``; nothing else changes. A module is imported only when a run names
its preference (:data:`REGISTRY` lists the names without importing them), so a run's identity
(:mod:`mpac.identity`) covers the preferences it uses and no other.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterator, Mapping
from typing import Any

from omegaconf import OmegaConf

from mpac.preferences.base import Preference, PreferenceConfig, PreferenceContext

NOT_PREFERENCES = ("base",)  # modules of this package that define no preference


def preference_module(name: str) -> str:
    """The module a preference lives in."""
    return f"{__name__}.{name}"


class _Registry(Mapping[str, type[Preference]]):
    """Every preference by name; a preference's module is imported when it is looked up."""

    def _names(self) -> list[str]:
        found = (m.name for m in pkgutil.iter_modules(__path__))
        return sorted(n for n in found if n not in NOT_PREFERENCES and not n.startswith("_"))

    def __getitem__(self, name: str) -> type[Preference]:
        if name not in self._names():
            raise KeyError(name)
        module = importlib.import_module(preference_module(name))
        for obj in vars(module).values():
            is_preference = isinstance(obj, type) and issubclass(obj, Preference)
            if is_preference and vars(obj).get("name") == name:
                return obj
        raise LookupError(f"{module.__file__} defines no Preference subclass named {name!r}")

    def __contains__(self, name: object) -> bool:
        return name in self._names()

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())


REGISTRY: Mapping[str, type[Preference]] = _Registry()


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
