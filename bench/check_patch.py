"""Run the pinned tests on a copy of the working tree with ``bench/trainer_speedups.patch`` applied.

    python -m bench.check_patch [extra pytest args]

The copy holds the tracked and untracked (not ignored) files; ``mpac`` is imported from it through
``PYTHONPATH``, so the working tree is never touched.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PATCH = ROOT / "bench" / "trainer_speedups.patch"
PINNED = [
    "tests/test_regression.py",
    "tests/test_learning.py::test_same_seed_gives_identical_metrics",
]


def patched_copy(dest: Path, patch: Path = PATCH) -> None:
    """Copy the working tree's files to ``dest`` and apply ``patch`` there."""
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-co", "--exclude-standard"],
                           capture_output=True, text=True, check=True).stdout.split()  # fmt: skip
    for name in files:
        source = ROOT / name
        if source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)
    subprocess.run(["patch", "-p1", "-d", str(dest), "--forward", "-i", str(patch)], check=True)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    with tempfile.TemporaryDirectory(prefix="mpac-patched-") as tmp:
        patched_copy(Path(tmp))
        env = {**os.environ, "PYTHONPATH": tmp}
        return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                               *PINNED, *argv], cwd=tmp, env=env).returncode  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
