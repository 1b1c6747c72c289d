"""Which sweeps' runs the robustness study reads (:func:`mpac.report.study.studied_artefacts`),
known to planning without importing the claims (torch, scipy: seconds of every plan): kept in the
per-user cache (:mod:`mpac.plan.usercache`) under the code key and a digest of ``mpac/report/``.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

from mpac.plan.usercache import cache_file, code_key, read_versions, write_versions

STUDY_FILE = "study-reads.json"
REPORT = Path(__file__).resolve().parent  # mpac/report/


def _report_version() -> str:
    """The code key and a digest of every file of ``mpac/report/``."""
    digest = hashlib.sha256(code_key().encode())
    for path in sorted(REPORT.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            digest.update(path.relative_to(REPORT).as_posix().encode() + b"\0")
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


@cache
def studied_artefacts() -> list[str]:
    """:func:`mpac.report.study.studied_artefacts`, from the cache where this code's is there."""
    path, version = cache_file(STUDY_FILE), _report_version()
    found = read_versions(path).get(version, {}).get("artefacts")
    if not (isinstance(found, list) and all(isinstance(a, str) for a in found)):
        from mpac.report import study  # here: it imports the claims (torch, scipy)

        found = study.studied_artefacts()
        stored = read_versions(path)  # again: another plan may have written since
        stored[version] = {"artefacts": found}
        write_versions(path, stored, version)
    return list(found)
