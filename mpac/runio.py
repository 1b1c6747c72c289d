"""Writing files so that a reader never sees half of one, and what made them (code version,
machine, library versions). Which files a run writes, and what they hold: :mod:`mpac.runfiles`."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import socket
import subprocess
import tempfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import IO, Any


def atomic_write(path: str | Path, write: Callable[[IO], None], mode: str = "w") -> None:
    """Write to a temporary file beside ``path``, then rename it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    atomic_write(path, lambda f: f.write(text))


def write_json(path: str | Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


# The workflow's outputs, not its code: rewriting a committed run (a forced rerun) or the report
# while a run trains must not mark that run's code as dirty.
OUTPUT_DIRS = ("results", "paper")


def code_version(root: Path | None = None) -> str:
    """The git commit of the code, with ``-dirty`` if files outside ``OUTPUT_DIRS`` have changes
    (untracked ones included), else the package version."""
    root = root or Path(__file__).resolve().parent.parent
    try:
        commit = _git(root, "rev-parse", "--short=12", "HEAD")
        excluded = [f":(exclude){d}" for d in OUTPUT_DIRS]
        changes = _git(root, "status", "--porcelain", "--", ".", *excluded)
        return commit + ("-dirty" if changes else "")
    except (OSError, subprocess.SubprocessError):
        return f"mpac-{metadata.version('mpac')}"


def _git(root: Path, *args: str) -> str:
    out = subprocess.run(
        ["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True
    )
    return out.stdout.strip()


def machine_info() -> dict[str, Any]:
    return {
        "hostname": socket.gethostname(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
    }


def library_versions() -> dict[str, str]:
    versions = {}
    for name in ("torch", "gymnasium", "ale-py", "numpy", "hydra-core"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def file_sha256(path: str | Path) -> str:
    """The sha256 of a file's bytes, read in blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_digests(folder: str | Path, names: tuple[str, ...]) -> dict[str, str]:
    """``{name: sha256}`` of the files of ``folder`` that a run's summary vouches for."""
    return {name: file_sha256(Path(folder, name)) for name in names if Path(folder, name).exists()}


def demos_digest(path: str | Path) -> str:
    """What a demonstration file holds, by content: the digest of its arrays that its ``meta``
    records (:mod:`mpac.demos`), not of the file, whose ``created_at`` differs at each remake."""
    import numpy as np  # lazily: the file IO above needs none

    with np.load(path) as npz:
        return json.loads(npz["meta"].tobytes().decode())["sha256"]
