"""The per-user cache of what planning learns about one version of the code.

Planning checks things that cost seconds and depend on the code alone: each variant's composed
config (:mod:`mpac.plan.check`) and the names the package's registries know
(:mod:`mpac.plan.registry`). Each is a JSON file of ``{code key: entries}`` in one
folder per user, not per checkout, so that clones and copies of checked code share it.
"""

from __future__ import annotations

import hashlib
import json
import os
from contextlib import suppress
from functools import cache
from importlib import metadata
from pathlib import Path

CACHE_DIR_VARIABLE = "MPAC_CACHE_DIR"  # where the cache is kept, if set (CI and tests set it)
KEPT_VERSIONS = 8  # code keys whose entries a file keeps, the most recent


def cache_file(name: str) -> Path:
    """``$MPAC_CACHE_DIR``, else ``$XDG_CACHE_HOME/mpac``, else ``~/.cache/mpac``, then ``name``."""
    folder = os.environ.get(CACHE_DIR_VARIABLE)
    if not folder:
        folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "mpac"
    return Path(folder) / name


def read_versions(path: Path) -> dict[str, dict]:
    """``{code key: entries}``, oldest first; {} if absent or unreadable."""
    try:
        stored = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(stored, dict) or not all(isinstance(v, dict) for v in stored.values()):
        return {}  # not this layout: start anew
    return stored


def write_versions(path: Path, stored: dict[str, dict], version: str) -> None:
    """Save with ``version`` the most recent and only :data:`KEPT_VERSIONS` kept. Atomic: cluster
    jobs and other checkouts parse the workflow at once and read the file while it is written;
    of two plans writing at once one's new entries may be lost, and are found again later."""
    ordered = {v: entries for v, entries in stored.items() if v != version}
    ordered[version] = stored.get(version, {})
    kept = dict(list(ordered.items())[-KEPT_VERSIONS:])
    partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial.write_text(json.dumps(kept, indent=0))
        partial.replace(path)
    except OSError:  # a read-only home: plan without a cache, as correct and only slower
        with suppress(OSError):
            partial.unlink(missing_ok=True)


PACKAGE = Path(__file__).resolve().parent.parent  # mpac/
KEY_LIBRARIES = ("hydra-core", "omegaconf")  # what composes the configs planning checks


@cache
def code_key() -> str:
    """The key of this code's entries: a digest of every source and config of the package and
    of the libraries that compose configs. A cache key, not a run's identity (mpac.identity):
    any edit makes new entries, which costs only the first plan of the new code."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*")):
        if path.suffix in (".py", ".yaml") and "__pycache__" not in path.parts:
            digest.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0")
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    for name in KEY_LIBRARIES:
        with suppress(metadata.PackageNotFoundError):
            digest.update(f"{name}=={metadata.version(name)}".encode())
    return digest.hexdigest()[:16]
