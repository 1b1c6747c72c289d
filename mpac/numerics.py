"""The numerics version: a hash of everything that decides a run's numbers.

``numerics_version()`` hashes the package's sources (``*.py``) and configs (``conf/**.yaml``)
and the installed versions of the libraries that compute or seed something. It is recorded in
every run's ``summary.json`` and is a param of the workflow's training rules, so that a run made
by other code counts as not done.

Left out, because no run imports them (``tests/test_numerics.py`` checks that, by importing
every run's entry point):

- ``mpac/report/``: reads finished runs and writes tables, figures and the report.
- ``mpac/plan/``: plans sweeps (which runs, with which overrides); the overrides themselves reach
  a run through its config and are the training rule's other params.
- ``mpac/record.py``: a person playing; its demonstrations are a file a run reads, and the
  workflow does not remake them.

Everything a run imports is in, file IO included: ``runio`` writes the numbers (a changed float
format changes ``metrics.csv``) and a resumed run reads its checkpoint back through it.
"""

from __future__ import annotations

import hashlib
from functools import cache
from importlib import metadata
from pathlib import Path

from mpac.runio import library_versions

PACKAGE = Path(__file__).resolve().parent
EXCLUDED = ("report", "plan", "record.py")  # paths relative to the package; see above
SUFFIXES = (".py", ".yaml")
# beyond runio's (torch, gymnasium, ale-py, numpy, hydra-core): the peer's, and the configs'
MORE_LIBRARIES = ("stable-baselines3", "omegaconf")


def numerics_files(package: Path = PACKAGE) -> list[Path]:
    """The files hashed, sorted by their path in the package."""
    files = []
    for path in package.rglob("*"):
        rel = path.relative_to(package)
        if path.suffix not in SUFFIXES or not path.is_file() or "__pycache__" in rel.parts:
            continue
        if rel.parts[0] in EXCLUDED:
            continue
        files.append(path)
    return sorted(files, key=lambda p: p.relative_to(package).as_posix())


def numerics_libraries() -> dict[str, str]:
    """The installed versions of the libraries that compute, seed or compose something."""
    versions = library_versions()
    for name in MORE_LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def compute_numerics_version(
    package: Path = PACKAGE, libraries: dict[str, str] | None = None
) -> str:
    """16 hex digits of a sha256 over each file's package path and bytes, then the libraries."""
    digest = hashlib.sha256()
    for path in numerics_files(package):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    libraries = numerics_libraries() if libraries is None else libraries
    for name, version in sorted(libraries.items()):
        digest.update(f"{name}=={version}\n".encode())
    return digest.hexdigest()[:16]


@cache
def numerics_version() -> str:
    """This checkout's numerics version (computed once per process)."""
    return compute_numerics_version()
