"""The names and seeds a sweep is checked against, known to planning without importing torch.

A sweep names algos, preferences and seeds, and a variant needs demonstrations where one of its
preferences does. Those facts have one home each: :data:`mpac.config.ALGOS` (the files of
``mpac/conf/algo/``), :data:`mpac.config.NO_PREFERENCES`, :data:`mpac.preferences.REGISTRY` and
:data:`mpac.seeding.MAX_SEED`. Those modules import torch, about 2 s of every ``snakemake``
call (and every cluster job parses the workflow again), so :func:`registry` keeps the facts in
the per-user cache (:mod:`mpac.plan.usercache`) under the code key, which covers those
modules and their configs: only the first plan of new code imports them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import cache

from mpac.plan.usercache import cache_file, code_key, read_versions, write_versions

REGISTRY_FILE = "registry.json"


@dataclass(frozen=True)
class Registry:
    """What planning checks a sweep's names and seeds against."""

    algos: tuple[str, ...]
    no_preferences: tuple[str, ...]  # the algos that take no preferences
    needs_demonstrations: dict[str, bool]  # every preference, by name
    max_seed: int  # mpac.train refuses larger seeds

    @classmethod
    def from_package(cls) -> Registry:
        """Read from where the facts are defined (this imports torch)."""
        from mpac.config import ALGOS, NO_PREFERENCES
        from mpac.preferences import REGISTRY
        from mpac.seeding import MAX_SEED

        needs = {name: bool(REGISTRY[name].needs_demonstrations) for name in sorted(REGISTRY)}
        return cls(tuple(ALGOS), tuple(NO_PREFERENCES), needs, int(MAX_SEED))

    @classmethod
    def from_entry(cls, entry: dict | None) -> Registry | None:
        """From a cache entry (:func:`dataclasses.asdict` of one), or None where it is not one."""
        if not isinstance(entry, dict):
            return None
        try:
            needs = dict(entry["needs_demonstrations"])
            bare, max_seed = tuple(entry["no_preferences"]), int(entry["max_seed"])
            return cls(tuple(entry["algos"]), bare, needs, max_seed)
        except (TypeError, KeyError, ValueError):
            return None


@cache
def registry() -> Registry:
    """This checkout's registry: from the cache where its code key is there, else read
    from the package and cached."""
    path, version = cache_file(REGISTRY_FILE), code_key()
    found = Registry.from_entry(read_versions(path).get(version))
    if found is None:
        found = Registry.from_package()
        stored = read_versions(path)  # again: another plan may have written since
        stored[version] = asdict(found)
        write_versions(path, stored, version)
    return found

