"""Is a cached run whole: do its files hold what was written, and belong together?

:func:`run_problem` is asked by planning (a damaged run is named and planned again) and by every
aggregator (a damaged run is read by no table or figure). A run's ``summary.json`` records the
sha256 of ``metrics.csv`` and ``config.yaml`` (:data:`mpac.runfiles.DIGESTED`); its identity
marker (``identity-<id>.json``, :mod:`mpac.identity`) records the sha256 of ``summary.json``.
A cut or edited file, or files of two runs mixed, no longer match. Torch-free: planning reads it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from mpac.identity import MARKER_RE
from mpac.runio import file_sha256

SUMMARY = "summary.json"


def markers(run_dir: str | Path) -> list[Path]:
    """The identity markers in a run folder (one, once the run is in place)."""
    folder = Path(run_dir)
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.iterdir() if MARKER_RE.match(p.name))


def read_marker(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def run_problem(
    run_dir: str | Path, names: tuple[str, ...] = ("metrics.csv", "config.yaml")
) -> str | None:
    """None where the run's files are whole and belong together, else one line saying why.

    A run with no digests recorded (made by hand before they were) is judged on what it has.
    """
    folder = Path(run_dir)
    try:
        summary = json.loads((folder / SUMMARY).read_text())
    except FileNotFoundError:
        return f"{folder}: no {SUMMARY} (the run did not finish)"
    except (OSError, ValueError) as exc:
        return f"{folder}: {SUMMARY} is unreadable ({type(exc).__name__})"
    recorded = summary.get("files", {}) if isinstance(summary, dict) else {}
    for name in names:
        path = folder / name
        if not path.exists():
            return f"{folder}: {name} is missing"
        if name in recorded and file_sha256(path) != recorded[name]:
            return f"{folder}: {name} is not the file its {SUMMARY} records (cut or edited)"
    for marker in markers(folder):
        data = read_marker(marker)
        if data is None:
            return f"{folder}: {marker.name} is unreadable"
        made = data.get("files", {}).get(SUMMARY)
        if made is not None and file_sha256(folder / SUMMARY) != made:
            return f"{folder}: {SUMMARY} is not the file its {marker.name} records (cut or edited)"
    return None
