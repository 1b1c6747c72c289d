"""Vouch for a change that moves no number, so that the cached runs it touches stay current.

``python -m mpac.plan.vouch --base <commit>`` takes every cached product (run or expert) that
the current checkout judges stale and that ``<commit>`` made, groups them by the code path they
took (kind, variant overrides, resumed or not), and runs each group briefly (smoke budget, seed
0), once under ``<commit>``'s code and once under ``HEAD``'s, on this machine; a group whose runs
resumed is also run killed after its first epoch and resumed. Where every output is equal bit
for bit (``metrics.csv`` less its timing columns, ``config.yaml`` less its paths, every tensor of
``policy.pt``), the group's cached runs get the marker of their current identity, which names
the record; where any differs, they stay stale and the workflow reruns them. The record,
``results/vouched/<base>-<head>.json``, says what was compared and what each side gave.

``python -m mpac.plan.vouch --check <record>`` runs the record's comparisons again and checks
that each run it lists carries the marker it left. Both need a clean checkout of ``HEAD`` (the
record names the commits that ran). Runs made before run identities (a ``numerics-<version>``
marker) count as made by ``<commit>`` where that commit's own numerics version is theirs.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from mpac.identity import MARKER_RE
from mpac.plan import layout
from mpac.plan.current import Expected, expert_overrides, state
from mpac.plan.stage import DIGESTED, write_marker
from mpac.plan.sweeps import SCALES, Plan, load_sweeps
from mpac.runcheck import SUMMARY, markers, run_problem
from mpac.runio import demos_digest, file_digests, file_sha256, machine_info, write_json

TIMING_COLUMNS = ("wall_s", "sps")  # mpac.runfiles.TIMING_COLUMNS: the machine's load, not code
BRIEF = ["scale=smoke", "seed=0"]  # every brief run: the smoke budget of its env
DROPPED = ("scale", "seed", "demos", "run_dir")  # replaced by the short run's own
RECORDS = "vouched"  # results/vouched/


class VouchError(RuntimeError):
    """A vouch that cannot be made as asked; the message says why."""


@dataclass
class Group:
    """Cached products that took one code path: one brief comparison stands for all."""

    entry: str  # run | expert
    env: str
    overrides: list[str]  # the short run's, less run_dir
    resumed: bool
    needs_demos: bool
    folders: list[str] = field(default_factory=list)
    manifests: list[dict] = field(default_factory=list)  # each folder's current identity


# ----------------------------------------------------------------------------- the two trees
def git(root: Path, *args: str) -> str:
    out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True)
    if out.returncode:
        raise VouchError(f"git {' '.join(args)}: {out.stderr.strip()}")
    return out.stdout.strip()


def extract(root: Path, commit: str, into: Path) -> Path:
    """The package of ``commit`` as a plain folder (``git archive``); returns the tree root."""
    data = subprocess.run(["git", "archive", commit, "mpac"], cwd=root, capture_output=True)
    if data.returncode:
        raise VouchError(f"git archive {commit}: {data.stderr.decode().strip()}")
    into.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(data.stdout)) as tar:
        tar.extractall(into, filter="data")
    return into


def legacy_version(tree: Path) -> str | None:
    """The numerics version a tree of the scheme before identities computes, if it has one."""
    code = "from mpac.numerics import numerics_version as v; print(v())"
    out = subprocess.run([sys.executable, "-c", code], cwd=tree, env=_env(tree),
                         capture_output=True, text=True)  # fmt: skip
    return out.stdout.strip() or None if out.returncode == 0 else None


def _env(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1",
            "PYTHONDONTWRITEBYTECODE": "1"}  # fmt: skip


# ----------------------------------------------------------------------------- which products
def _brief(overrides: list[str]) -> list[str]:
    kept = [o for o in overrides if o.partition("=")[0].lstrip("+~") not in DROPPED
            and not o.lstrip("+~").startswith("budget.")]  # fmt: skip
    return [*kept, *BRIEF]


# Run in the base's tree: the identity its own code (its mpac.identity included) expects of
# each cached product, so that a change to how identities are computed still finds what it made.
BASE_IDENTITIES = """
import json, sys
results, sweeps, tree = sys.argv[1:4]
sys.path[:] = [tree, *(p for p in sys.path if p not in ("", "."))]  # the tree's mpac, not ours
from mpac.plan import layout
from mpac.plan.current import Expected
from mpac.plan.sweeps import SCALES, load_sweeps
plan = load_sweeps(sweeps, user=True)
expected = Expected(plan, results)
found = {}
for scale in SCALES:
    for cell in plan.cells(scale):
        found[str(cell.run_dir(results, scale))] = expected.run(scale, cell)["identity"]
    for env in plan.demo_sources:
        found[str(layout.expert_dir(results, scale, env))] = expected.expert(scale, env)["identity"]
print(json.dumps(found))
"""


def base_identities(tree: Path, results: str, sweeps: str) -> dict[str, str] | None:
    """``{folder: identity}`` as the base's own code computes them, or None for a base from
    before run identities (its products are matched by :func:`legacy_version`)."""
    out = subprocess.run([sys.executable, "-c", BASE_IDENTITIES, results, sweeps, str(tree)],
                         env=_env(tree), capture_output=True, text=True)  # fmt: skip
    return json.loads(out.stdout) if out.returncode == 0 else None


def _made_by_base(folder: str, base_expected: dict, base_legacy: str | None,
                  base_own: dict[str, str] | None = None) -> bool:  # fmt: skip
    found = markers(folder)
    if found:
        match = MARKER_RE.match(found[-1].name)
        identity = (base_own or {}).get(folder, base_expected["identity"])
        return bool(match) and match.group(1) == identity
    legacy = [p.name for p in Path(folder).glob(f"{layout.LEGACY_PREFIX}*")]
    return base_legacy is not None and legacy == [f"{layout.LEGACY_PREFIX}{base_legacy}"]


def stale_groups(plan: Plan, results: str, base_pkg: Path, base_legacy: str | None,
                 base_own: dict[str, str] | None = None,
                 ) -> tuple[list[Group], list[str]]:  # fmt: skip
    """The groups of stale cached products that the base made (by ``base_own``'s identities,
    where given), and those it did not make."""
    now, then = Expected(plan, results), Expected(plan, results, base_pkg)
    groups: dict[tuple, Group] = {}
    other: list[str] = []

    def add(entry: str, env: str, folder: str, overrides: list[str], needs: bool,
            expected: dict, base: dict) -> None:  # fmt: skip
        if not Path(folder, SUMMARY).exists() or state(folder, expected).cause is None:
            return
        if run_problem(folder) or not _made_by_base(folder, base, base_legacy, base_own):
            other.append(folder)
            return
        summary = json.loads(Path(folder, SUMMARY).read_text())
        brief = _brief(overrides)
        family = expected["kind"]["env"]
        key = (entry, family, _path_key(brief), bool(summary.get("resumed")))
        group = groups.setdefault(key, Group(entry, env, brief, key[-1], needs))
        group.folders.append(folder)
        group.manifests.append(expected)

    for scale in SCALES:
        for cell in plan.cells(scale):
            folder = str(cell.run_dir(results, scale))
            add("run", cell.env, folder, now.run_overrides(scale, cell), cell.variant.needs_demos,
                now.run(scale, cell), then.run(scale, cell))  # fmt: skip
        for env, source in plan.demo_sources.items():
            folder = layout.expert_dir(results, scale, env)
            add("expert", env, folder, expert_overrides(source, scale), False,
                now.expert(scale, env), then.expert(scale, env))  # fmt: skip
    return list(groups.values()), sorted(set(other))


def _path_key(brief: list[str]) -> tuple:
    """What decides a brief run's code path, beside its kind: its overrides less the env's name
    (every game of a family runs one path)."""
    return tuple(o for o in brief if not o.startswith("env="))


# ----------------------------------------------------------------------------- brief runs
STOP_AFTER_FIRST_EPOCH = """
import os, runpy, sys
import mpac.run as driver
save = driver.save_checkpoint
def save_then_stop(run_dir, state):
    save(run_dir, state)
    os._exit(75)  # killed after the first epoch's checkpoint
driver.save_checkpoint = save_then_stop
sys.argv = sys.argv[1:]
runpy.run_module(sys.argv[0], run_name="__main__")
"""


def _command(entry: str) -> str:
    return {"run": "mpac.train", "expert": "mpac.expert"}[entry]


def brief_run(tree: Path, group: Group, out: Path, resumed: bool, demos: Path | None) -> str:
    """Run the group's brief run under ``tree``'s code into ``out``; the digest of its outputs."""
    args = [*group.overrides, f"run_dir={out}", "progress=none", "threads=1", "device=cpu",
            "logger=[csv]", *([f"demos={demos}"] if group.needs_demos else [])]  # fmt: skip
    module = _command(group.entry)
    if resumed:
        stop = [sys.executable, "-c", STOP_AFTER_FIRST_EPOCH, module, *args]
        stopped = subprocess.run(stop, cwd=tree, env=_env(tree), capture_output=True, text=True)
        if stopped.returncode != 75:
            raise VouchError(f"{module} {' '.join(args)} under {tree.name} did not stop after "
                             f"its first epoch: {stopped.stderr.strip()[-500:]}")  # fmt: skip
    done = subprocess.run([sys.executable, "-m", module, *args], cwd=tree, env=_env(tree),
                          capture_output=True, text=True)  # fmt: skip
    if done.returncode:
        raise VouchError(f"{module} {' '.join(args)} under {tree.name} failed: "
                         f"{done.stderr.strip()[-500:]}")  # fmt: skip
    return outputs_digest(out)


def outputs_digest(run_dir: Path) -> str:
    """What a run computed, bit for bit: its metrics rows less the timing columns, its config
    less the paths it names and its precision, and every tensor of its policy."""
    import torch  # lazily: planning imports this module's neighbours without torch

    digest = hashlib.sha256()
    rows = list(csv.reader(io.StringIO((run_dir / "metrics.csv").read_text())))
    keep = [i for i, name in enumerate(rows[0]) if name not in TIMING_COLUMNS]
    for row in rows:
        digest.update(",".join(row[i] for i in keep).encode() + b"\n")
    for line in (run_dir / "config.yaml").read_text().splitlines():
        # precision as asked (auto) or as picked is how, not what (mpac.learner.pick_precision)
        if not line.startswith(("run_dir:", "demos:")) and not line.lstrip().startswith(
            "precision:"
        ):
            digest.update(line.encode() + b"\n")
    policy = torch.load(run_dir / "policy.pt", map_location="cpu", weights_only=True)
    policy.get("meta", {}).pop("precision", None)
    _digest_tree(digest, policy)
    return digest.hexdigest()[:16]


def _digest_tree(digest: Any, obj: Any) -> None:
    import torch

    if isinstance(obj, torch.Tensor):
        digest.update(f"{obj.dtype}{tuple(obj.shape)}".encode())
        digest.update(obj.detach().cpu().contiguous().view(-1).view(torch.uint8).numpy().tobytes())
    elif isinstance(obj, dict):
        for key in sorted(obj, key=str):
            digest.update(str(key).encode())
            _digest_tree(digest, obj[key])
    elif isinstance(obj, list | tuple):
        for item in obj:
            _digest_tree(digest, item)
    else:
        digest.update(repr(obj).encode())


def brief_demos(tree: Path, env: str, work: Path) -> Path:
    """A tiny demonstration file for the short runs that read one: a smoke expert of ``env``
    and 200 of its transitions, made by ``tree``'s code."""
    expert, demos = work / f"expert-{env}", work / f"demos-{env}.npz"
    for cmd in (["mpac.expert", f"env={env}", "scale=smoke", f"run_dir={expert}", "progress=none"],
                ["mpac.demos", f"policy={expert}/policy.pt", f"env={env}", "seed=0",
                 "transitions=200", f"out={demos}"]):  # fmt: skip
        done = subprocess.run([sys.executable, "-m", *cmd], cwd=tree, env=_env(tree),
                              capture_output=True, text=True)  # fmt: skip
        if done.returncode:
            raise VouchError(f"{' '.join(cmd)}: {done.stderr.strip()[-500:]}")
    return demos


def compare(base: Path, head: Path, groups: list[Group], work: Path, jobs: int) -> list[dict]:
    """Each group's brief runs under both trees: one entry per group with the digests."""
    demo_envs = sorted({g.env for g in groups if g.needs_demos})
    demos = {env: brief_demos(head, env, work / "demos") for env in demo_envs}

    done: list[int] = []

    def one(index: int) -> dict:
        group = groups[index]
        paths = {"fresh": False, **({"resumed": True} if group.resumed else {})}
        digests = {}
        for path, resumed in paths.items():
            digests[path] = {
                side: brief_run(tree, group, work / side / f"{index}-{path}", resumed,
                                demos.get(group.env))
                for side, tree in (("base", base), ("head", head))
            }  # fmt: skip
        equal = all(d["base"] == d["head"] for d in digests.values())
        done.append(index)
        what = f"{group.entry} {' '.join(group.overrides)}" + (" resumed" if group.resumed else "")
        print(f"mpac.plan.vouch: {len(done)}/{len(groups)} {what}: "
              f"{'equal' if equal else 'DIFFERS'}", file=sys.stderr, flush=True)  # fmt: skip
        return {"entry": group.entry, "env": group.env, "overrides": group.overrides,
                "needs_demos": group.needs_demos, "resumed": group.resumed, "outputs": digests,
                "equal": equal, "runs": group.folders}  # fmt: skip

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        compared = list(pool.map(one, range(len(groups))))
    for env, path in demos.items():  # the recorder itself, on one policy, under both trees
        policy = path.parent / f"expert-{env}" / "policy.pt"
        sides = {}
        for side, tree in (("base", base), ("head", head)):
            out = work / side / f"demos-{env}.npz"
            args = [f"policy={policy}", *demos_overrides_brief(env), f"out={out}"]
            done = subprocess.run([sys.executable, "-m", "mpac.demos", *args], cwd=tree,
                                  env=_env(tree), capture_output=True, text=True)  # fmt: skip
            if done.returncode:
                raise VouchError(f"mpac.demos under {side}: {done.stderr.strip()[-500:]}")
            sides[side] = demos_digest(out)
        compared.append({"entry": "demos", "env": env, "overrides": demos_overrides_brief(env),
                         "outputs": {"fresh": sides}, "equal": sides["base"] == sides["head"],
                         "runs": []})  # fmt: skip
    return compared


def demos_overrides_brief(env: str) -> list[str]:
    return [f"env={env}", "seed=0", "transitions=200"]


# ----------------------------------------------------------------------------- the record
def restamp(folder: str, expected: dict, record: str) -> None:
    """Give a vouched product the marker of its current identity (and, made before digests
    were recorded, its summary the digests of its files)."""
    path = Path(folder, SUMMARY)
    summary = json.loads(path.read_text())
    if "files" not in summary:
        write_json(path, {**summary, "files": file_digests(folder, DIGESTED)})
    data = {**expected, "vouched": record}
    write_marker(Path(folder), f"identity-{expected['identity']}.json", data,
                 {SUMMARY: file_sha256(path)})  # fmt: skip


def vouch(root: Path, base: str, results: str, sweeps: str, jobs: int, dry_run: bool) -> int:
    head = git(root, "rev-parse", "HEAD")
    if git(root, "status", "--porcelain", "--", "mpac"):
        raise VouchError("mpac/ has uncommitted changes: commit them, so the record names the "
                         "code that ran")  # fmt: skip
    base = git(root, "rev-parse", base)
    plan = load_sweeps(sweeps, user=True)
    with tempfile.TemporaryDirectory(prefix="mpac-vouch-") as tmp:
        work = Path(tmp)
        base_tree = extract(root, base, work / "trees" / "base")
        head_tree = extract(root, head, work / "trees" / "head")
        groups, other = stale_groups(plan, results, base_tree / "mpac", legacy_version(base_tree),
                                     base_identities(base_tree, results, sweeps))  # fmt: skip
        runs = sum(len(g.folders) for g in groups)
        print(f"mpac.plan.vouch: {runs} stale cached products made by {base[:12]}, in "
              f"{len(groups)} code paths; {len(other)} other stale ones are not for vouching",
              file=sys.stderr)  # fmt: skip
        if dry_run or not groups:
            return 0
        compared = compare(base_tree, head_tree, groups, work, jobs)
    name = f"{base[:12]}-{head[:12]}.json"
    record_path = Path(results, RECORDS, name)
    record = {"base": base, "head": head, "machine": machine_info(),
              "made_at": datetime.now(UTC).isoformat(timespec="seconds"),
              "compared": compared}  # fmt: skip
    write_json(record_path, record)
    kept = 0
    for group, entry in zip(groups, compared, strict=False):
        if entry["equal"]:
            for folder, expected in zip(group.folders, group.manifests, strict=True):
                restamp(folder, expected, str(record_path))
            kept += len(group.folders)
    differ = [e for e in compared if not e["equal"]]
    for entry in differ:
        print(f"mpac.plan.vouch: differs: {entry['entry']} {' '.join(entry['overrides'])}: "
              f"{len(entry['runs'])} cached products stay stale", file=sys.stderr)  # fmt: skip
    print(f"mpac.plan.vouch: {kept} cached products stay current ({record_path}); "
          f"{runs - kept} differ and are rerun by the workflow", file=sys.stderr)  # fmt: skip
    return 1 if differ else 0


def check(root: Path, record_path: Path, jobs: int) -> int:
    """Run a record's comparisons again; check its runs carry the markers it left."""
    record = json.loads(record_path.read_text())
    problems = []
    with tempfile.TemporaryDirectory(prefix="mpac-vouch-") as tmp:
        work = Path(tmp)
        base_tree = extract(root, record["base"], work / "trees" / "base")
        head_tree = extract(root, record["head"], work / "trees" / "head")
        groups = [
            Group(e["entry"], e["env"], e["overrides"], e["resumed"], e["needs_demos"], e["runs"])
            for e in record["compared"]
            if e["entry"] != "demos"
        ]
        again = compare(base_tree, head_tree, groups, work, jobs)
    recorded = [e for e in record["compared"] if e["entry"] != "demos"]
    for was, now in zip(recorded, [e for e in again if e["entry"] != "demos"], strict=True):
        if was["equal"] != now["equal"]:
            verdicts = {True: "equal", False: "differing"}
            problems.append(f"{now['entry']} {' '.join(now['overrides'])}: recorded as "
                            f"{verdicts[was['equal']]}, {verdicts[now['equal']]} now")  # fmt: skip
    for entry in record["compared"]:
        for folder in entry["runs"] if entry["equal"] else []:
            found = markers(folder)
            data = json.loads(found[-1].read_text()) if found else {}
            if data.get("vouched") != str(record_path):
                problems.append(f"{folder}: its marker does not name this record")
    for line in problems:
        print(f"mpac.plan.vouch: {line}", file=sys.stderr)
    verdict = f"{len(problems)} problems" if problems else "each as recorded, every marker in place"
    print(f"mpac.plan.vouch: {record_path}: {len(again)} comparisons run again: {verdict}",
          file=sys.stderr)  # fmt: skip
    return 1 if problems else 0


def main(argv: Iterable[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mpac.plan.vouch",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--base", help="the commit whose cached products to vouch for")
    what.add_argument("--check", type=Path, help="a record to run again")
    parser.add_argument("--results", default="results")
    parser.add_argument("--sweeps", default="sweeps")
    parser.add_argument("--jobs", type=int, default=2, help="brief runs side by side")
    parser.add_argument("--dry-run", action="store_true", help="say what would be compared")
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    root = Path.cwd()
    try:
        if args.check:
            return check(root, args.check, args.jobs)
        return vouch(root, args.base, args.results, args.sweeps, args.jobs, args.dry_run)
    except VouchError as error:
        print(f"mpac.plan.vouch: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
