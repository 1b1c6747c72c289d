"""Move a finished job's files from its staging folder into its run folder.

``python -m mpac.plan.stage <staging> <run_dir> <numerics version>``, the last step of the
workflow's training and expert jobs. A job trains into ``<run_dir>.staging``
(:func:`mpac.plan.layout.staging_dir`) and only a finished run replaces the earlier one, so a
rerun that crashes, is killed or is refused leaves the cell's committed ``metrics.csv``,
``summary.json`` and ``config.yaml`` as they were (the rules mark them ``update()``, so that
Snakemake does not delete them before the job either). ``summary.json`` moves last, then the
numerics marker (:func:`mpac.plan.layout.numerics_marker`) replaces the old one.

The job's own numerics version (recorded in its ``summary.json``) must be the planner's: the
planner names the marker, the job computes the version from the libraries of the environment it
runs in. A job run in another environment (a conda env of other versions, say) is refused here,
with its staging folder kept, rather than committed under a version it was not made by.
"""

from __future__ import annotations

import json
import re
import shutil
import sys
from pathlib import Path

from mpac.plan.layout import NUMERICS_PREFIX, numerics_marker

LAST = "summary.json"  # its presence marks a complete run (mpac.runfiles)


class StageError(RuntimeError):
    """A staging folder that is not a finished run of the expected numerics version."""


def publish_staged(staging: Path, run_dir: Path, version: str) -> None:
    """Replace ``run_dir``'s files with ``staging``'s, then mark them with ``version``."""
    summary_path = staging / LAST
    if not summary_path.exists():
        raise StageError(f"{staging}: no {LAST}; the run did not finish")
    made_by = json.loads(summary_path.read_text()).get("numerics_version")
    if made_by != version:
        raise StageError(
            f"{staging}: made by numerics version {made_by}, the plan expects {version}: "
            "plan and run the jobs in one software environment (docs/WORKFLOW.md)"
        )
    config = staging / "config.yaml"
    if config.exists():  # the config says where the run lives, not where it was staged
        text = re.sub(r"(?m)^run_dir: .*$", f"run_dir: {run_dir}", config.read_text(), count=1)
        config.write_text(text)
    run_dir.mkdir(parents=True, exist_ok=True)
    entries = sorted(staging.iterdir(), key=lambda p: p.name == LAST)
    for entry in entries:
        target = run_dir / entry.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        entry.replace(target)
    for old in run_dir.glob(f"{NUMERICS_PREFIX}*"):
        old.unlink()
    (run_dir / numerics_marker(version)).write_text(version + "\n")
    staging.rmdir()


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 3:
        print("usage: python -m mpac.plan.stage <staging> <run_dir> <numerics version>",
              file=sys.stderr)  # fmt: skip
        return 2
    try:
        publish_staged(Path(args[0]), Path(args[1]), args[2])
    except StageError as error:
        print(f"mpac.plan.stage: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
