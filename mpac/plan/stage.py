"""Put a finished job's product in place, with the marker of its identity.

``python -m mpac.plan.stage <staging> <run_dir> <marker> <run|expert> [--reads k=id] -- <args>``
is the last step of the workflow's training and expert jobs. A job trains into
``<run_dir>.staging`` (:func:`mpac.plan.layout.staging_dir`) and only a finished run replaces
the earlier one, so a rerun that crashes, is killed or is refused leaves the cell's committed
``metrics.csv``, ``summary.json`` and ``config.yaml`` as they were. ``summary.json`` moves last,
then the identity marker (:mod:`mpac.plan.current`) replaces the old one.

``python -m mpac.plan.stage --mark <folder> <marker> demos [--reads k=id] -- <overrides>``
marks a demonstration file (``<folder>/demos.npz``) the same way.

A published config names where its run lives and the demonstrations it read from the results
folder's own name on (:func:`mpac.plan.layout.portable`), whatever path the workflow was given.
``python -m mpac.plan.stage --portable <folder>...`` writes a finished product's config so, and
its digests after it.

The identity is computed here, in the job's environment, from the job's own overrides, and must
be the one the plan asked for (the marker's name): a job run in another environment (a conda env
of other library versions, say) is refused, with its staging folder kept, rather than committed
under an identity it was not made by.
"""

from __future__ import annotations

import json
import re
import shutil
import sys
from pathlib import Path
from typing import Any

from mpac.identity import MARKER_RE, manifest
from mpac.plan.layout import LEGACY_PREFIX, portable
from mpac.runcheck import markers, read_marker
from mpac.runio import file_digests, file_sha256, write_json

LAST = "summary.json"  # its presence marks a complete run (mpac.runfiles)
DIGESTED = ("metrics.csv", "config.yaml")  # mpac.runfiles.DIGESTED (which imports torch)
DEMOS = "demos.npz"  # layout.demos_file's name
LOCATIONS = ("run_dir", "demos")  # config keys that say where files lie, not what decides numbers


class StageError(RuntimeError):
    """A staging folder that is not a finished product of the expected identity."""


def expected(marker: str, entry: str, overrides: list[str], reads: dict[str, str]) -> dict:
    """The product's manifest, checked against the identity the plan asked for."""
    match = MARKER_RE.match(marker)
    if not match:
        raise StageError(f"{marker!r} is not an identity marker (identity-<16 hex>.json)")
    data = manifest(entry, overrides, reads=reads)
    if data["identity"] != match.group(1):
        raise StageError(
            f"this environment computes identity {data['identity']}, the plan asked for "
            f"{match.group(1)}: plan and run the jobs in one software environment "
            "(docs/WORKFLOW.md)"
        )
    return data


def write_marker(folder: Path, marker: str, data: dict[str, Any], files: dict[str, str]) -> None:
    """Replace every earlier marker of ``folder`` with ``marker``, recording ``files``."""
    for old in folder.iterdir():
        if MARKER_RE.match(old.name) or old.name.startswith(LEGACY_PREFIX):
            old.unlink()
    write_json(folder / marker, {**data, "files": files})


def publish_staged(staging: Path, run_dir: Path, marker: str, data: dict[str, Any]) -> None:
    """Replace ``run_dir``'s files with ``staging``'s, then mark them."""
    summary_path = staging / LAST
    if not summary_path.exists():
        raise StageError(f"{staging}: no {LAST}; the run did not finish")
    config = staging / "config.yaml"
    if config.exists():  # the config says where the run lives, not where it was staged
        text = re.sub(r"(?m)^run_dir: .*$", f"run_dir: {run_dir}", config.read_text(), count=1)
        config.write_text(portable_locations(text))
    summary = json.loads(summary_path.read_text())
    write_json(summary_path, {**summary, "files": file_digests(staging, DIGESTED)})
    run_dir.mkdir(parents=True, exist_ok=True)
    for entry in sorted(staging.iterdir(), key=lambda p: p.name == LAST):
        target = run_dir / entry.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        entry.replace(target)
    write_marker(run_dir, marker, data, {LAST: file_sha256(run_dir / LAST)})
    staging.rmdir()


def portable_locations(config: str) -> str:
    """A config's text with each location (:data:`LOCATIONS`) as :func:`portable` spells it."""
    keys = "|".join(LOCATIONS)
    return re.sub(rf"(?m)^({keys}): (/.*)$", lambda m: f"{m[1]}: {portable(m[2])}", config)


def make_portable(folder: Path) -> bool:
    """Write a published product's config with portable locations, then its summary's digests
    and its markers' record of the summary; False where it was so already."""
    config, summary_path = folder / "config.yaml", folder / LAST
    if not summary_path.exists():
        raise StageError(f"{folder}: no {LAST}; not a finished product")
    text = config.read_text()
    if portable_locations(text) == text:
        return False
    config.write_text(portable_locations(text))
    summary = json.loads(summary_path.read_text())
    if "files" in summary:
        write_json(summary_path, {**summary, "files": file_digests(folder, DIGESTED)})
    for marker in markers(folder):
        data = read_marker(marker) or {}
        files = data.get("files", {})
        if LAST in files:
            write_json(marker, {**data, "files": {**files, LAST: file_sha256(summary_path)}})
    return True


def _parse(args: list[str]) -> tuple[list[str], dict[str, str], list[str]]:
    """(positional, reads, overrides) of the command line."""
    if "--" not in args:
        raise StageError("no overrides: expected ... -- <overrides>")
    split = args.index("--")
    head, overrides = args[:split], args[split + 1 :]
    reads, positional = {}, []
    while head:
        word = head.pop(0)
        if word == "--reads" and head:
            key, _, value = head.pop(0).partition("=")
            reads[key] = value
        else:
            positional.append(word)
    return positional, reads, overrides


USAGE = (
    "usage: python -m mpac.plan.stage <staging> <run_dir> <marker> <run|expert> "
    "[--reads key=identity] -- <overrides>\n"
    "       python -m mpac.plan.stage --mark <folder> <marker> demos [--reads ...] -- <overrides>\n"
    "       python -m mpac.plan.stage --portable <folder> [<folder> ...]"
)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        if args[:1] == ["--portable"] and len(args) > 1:
            changed = [folder for folder in args[1:] if make_portable(Path(folder))]
            print(f"mpac.plan.stage: {len(changed)} of {len(args) - 1} configs made portable",
                  file=sys.stderr)  # fmt: skip
            return 0
        positional, reads, overrides = _parse(args)
        if positional[:1] == ["--mark"] and len(positional) == 4:
            folder, marker, entry = Path(positional[1]), positional[2], positional[3]
            data = expected(marker, entry, overrides, reads)
            write_marker(folder, marker, data, {DEMOS: file_sha256(folder / DEMOS)})
        elif len(positional) == 4:
            staging, run_dir, marker, entry = positional
            data = expected(marker, entry, overrides, reads)
            publish_staged(Path(staging), Path(run_dir), marker, data)
        else:
            print(USAGE, file=sys.stderr)
            return 2
    except StageError as error:
        print(f"mpac.plan.stage: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
