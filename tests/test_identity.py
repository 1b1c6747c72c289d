"""A run's identity (mpac/identity.py): what decides its numbers, nothing more.

The identity of each kind of run must cover every module the run imports (checked by running
each kind and reading ``sys.modules``), change with a change that can move its numbers, and not
with a comment, a docstring, another kind's module or a library it does not call.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from mpac import identity
from mpac.identity import NOT_DECIDING_MODULES, PACKAGE, closure, kind_of, manifest

ROOT = PACKAGE.parent
PENDULUM_ALL = ["env=pendulum", "algo=mpac", "preferences=[entropy,conserve,reference,gail]"]
RUNS = {  # one of each kind of run the sweeps make: learner x env family x preferences
    "pendulum-mpac-all": PENDULUM_ALL,
    "pendulum-a2c": ["env=pendulum", "algo=a2c", "preferences=[]"],
    "pendulum-torque": ["env=pendulum", "algo=mpac", "preferences=[entropy,torque]"],
    "acrobot-mpac": ["env=acrobot", "algo=mpac", "preferences=[entropy,conserve]"],
    "pong-mpac": ["env=pong", "algo=mpac", "preferences=[entropy,conserve]"],
    "pong-a2c": ["env=pong", "algo=a2c", "preferences=[]"],
    "pendulum-sb3": ["env=pendulum", "algo=sb3_a2c", "preferences=[]"],
    "pong-sb3": ["env=pong", "algo=sb3_a2c", "preferences=[]"],
    "pendulum-sb3-ppo": ["env=pendulum", "algo=sb3_ppo", "preferences=[]"],
    "pong-sb3-ppo": ["env=pong", "algo=sb3_ppo", "preferences=[]"],
}
ALE_RUNS = {n for n in RUNS if n.startswith("pong")}
IMPORTED = """
import json, sys
from {entry} import main
code = main({args!r})
assert code == 0, code
print(json.dumps(sorted(m for m in sys.modules if m == "mpac" or m.startswith("mpac."))))
"""


def imported_by(entry: str, args: list[str]) -> set[str]:
    """The mpac modules a real smoke run of ``entry`` has imported by its end."""
    code = IMPORTED.format(entry=entry, args=args)
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         env=env, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    return set(json.loads(out.stdout.splitlines()[-1]))


@pytest.fixture(scope="module")
def demos(tmp_path_factory) -> Path:
    from tests.demo_fixtures import write_demos

    return write_demos(tmp_path_factory.mktemp("identity-demos"), 200)


def smoke(args: list[str], run_dir: Path, demos: Path) -> list[str]:
    extra = [f"demos={demos}"] if "reference" in str(args) or "gail" in str(args) else []
    return [*args, "scale=smoke", f"run_dir={run_dir}", "progress=none", *extra]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_the_identity_covers_every_module_a_run_imports(name, demos, tmp_path):
    """Fails where a run imports a module its identity does not cover: a dynamic import the
    closure cannot see, or a module left out by mistake."""
    args = RUNS[name]
    covered, _ = closure(kind_of("run", args).roots)
    imported = imported_by("mpac.train", smoke(args, tmp_path / "run", demos))
    missing = imported - set(covered) - set(NOT_DECIDING_MODULES)
    assert not missing, f"{name} imports modules its identity does not cover: {sorted(missing)}"
    assert "mpac.trainer" in covered or "sb3" in name  # the learner is covered, and ...
    assert ("mpac.envs.atari" in covered) == name.startswith("pong")  # ... only its env family


def test_the_identity_covers_what_experts_and_demonstrations_import(demos, tmp_path):
    args = ["env=pendulum", "scale=smoke", "seed=0"]
    expert = imported_by("mpac.expert", [*args, f"run_dir={tmp_path}/e", "progress=none"])
    assert not expert - set(closure(kind_of("expert", args).roots)[0]) - set(NOT_DECIDING_MODULES)
    recorder = ["env=pendulum", "seed=0", "transitions=50", f"policy={tmp_path}/e/policy.pt",
                f"out={tmp_path}/d.npz"]  # fmt: skip
    recorded = imported_by("mpac.demos", recorder)
    covered = closure(kind_of("demos", recorder).roots)[0]
    assert not recorded - set(covered) - set(NOT_DECIDING_MODULES)


def test_a_run_does_not_import_the_preferences_or_env_families_it_does_not_use(demos, tmp_path):
    imported = imported_by("mpac.train", smoke(RUNS["pendulum-a2c"], tmp_path, demos))
    preferences = {m for m in imported if m.startswith("mpac.preferences.")}
    assert preferences == {"mpac.preferences.base"}
    peers = {"mpac.peers.sb3", "mpac.peers.sb3_ppo"}
    assert not imported & {"mpac.envs.atari", "mpac.envs.classic", *peers, "mpac.demos"}


# ----------------------------------------------------------------------------- what changes it
@pytest.fixture
def package(tmp_path) -> Path:
    copy = tmp_path / "mpac"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def identities(package: Path = PACKAGE) -> dict[str, str]:
    return {name: manifest("run", args, reads={"demos": "d"}, package=package)["identity"]
            for name, args in RUNS.items()}  # fmt: skip


def changed(before: dict[str, str], after: dict[str, str]) -> set[str]:
    return {name for name in before if before[name] != after[name]}


def edit(package: Path, rel: str, old: str, new: str) -> None:
    path = package / rel
    text = path.read_text()
    assert old in text, f"{rel} no longer holds {old!r}: update this test"
    path.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize("rel", ["trainer.py", "networks.py", "envs/atari.py", "objective.py"])
def test_a_comment_or_docstring_changes_no_identity(package, rel):
    before = identities(package)
    path = package / rel
    text = path.read_text()
    first = text.index('"""') + 3
    path.write_text(text[:first] + "Reworded. " + text[first:] + "\n# only a comment\n")
    assert identities(package) == before
    path.write_text(text.replace("\n\n\n", "\n\n\n\n", 1))  # formatting
    assert identities(package) == before


def test_a_new_preference_module_and_config_change_no_identity(package):
    """The README's recipe: one module and one config file; no cached run reads either."""
    before = identities(package)
    (package / "preferences" / "lazy.py").write_text(
        "from mpac.preferences.base import Preference\n\n\nclass Lazy(Preference):\n"
        "    name = 'lazy'\n"
    )
    (package / "conf" / "preferences" / "lazy.yaml").write_text("lazy:\n  threshold: 1.0\n")
    assert identities(package) == before
    lazy = manifest("run", ["env=pendulum", "preferences=[entropy,lazy]"], package=package)
    assert "mpac/preferences/lazy.py" in lazy["code"]
    assert "mpac/conf/preferences/lazy.yaml" in lazy["configs"]


def test_a_change_to_the_ale_module_moves_only_ale_runs(package):
    before = identities(package)
    edit(package, "envs/atari.py", "import numpy as np", "import numpy as np\n\nUNUSED = 1")
    assert changed(before, identities(package)) == ALE_RUNS


def test_a_change_to_gail_moves_only_runs_with_gail(package):
    before = identities(package)
    edit(package, "preferences/gail.py", "import torch\n", "import torch\n\nUNUSED = 1\n")
    assert changed(before, identities(package)) == {"pendulum-mpac-all"}


@pytest.mark.parametrize("rel", ["trainer.py", "objective.py"])
def test_a_change_to_our_learner_moves_every_run_of_ours_and_no_peer_run(package, rel):
    before = identities(package)
    edit(package, rel, "import torch\n", "import torch\n\nUNUSED = 1\n")
    assert changed(before, identities(package)) == {n for n in RUNS if "sb3" not in n}


def test_a_change_to_a_peer_moves_the_runs_of_that_peer_and_those_built_on_it(package):
    """The PPO peer reuses the A2C peer's adapter: a change there moves both peers' runs."""
    before = identities(package)
    edit(package, "peers/sb3_ppo.py", "import torch\n", "import torch\n\nUNUSED = 1\n")
    assert changed(before, identities(package)) == {"pendulum-sb3-ppo", "pong-sb3-ppo"}
    edit(package, "peers/sb3.py", "import torch\n", "import torch\n\nUNUSED = 1\n")
    assert changed(before, identities(package)) == {n for n in RUNS if "sb3" in n}


def test_a_change_to_the_driver_moves_every_run(package):
    before = identities(package)
    edit(package, "run.py", "import sys\n", "import sys\n\nUNUSED = 1\n")
    assert changed(before, identities(package)) == set(RUNS)


def test_a_config_changes_the_runs_that_compose_it_and_only_by_its_values(package):
    before = identities(package)
    path = package / "conf" / "env" / "_atari.yaml"
    path.write_text("# reworded\n" + path.read_text())  # a comment: nothing
    assert identities(package) == before
    edit(package, "conf/env/_atari.yaml", "num_envs: 16", "num_envs: 8")
    assert changed(before, identities(package)) == ALE_RUNS


def test_a_library_version_moves_only_the_runs_that_import_it(monkeypatch):
    before = identities()
    real = identity.library_version.__wrapped__

    def bumped(name: str):
        return "99.0" if name.lower().replace("_", "-") == bump else real(name)

    for bump, moved in (("ale-py", ALE_RUNS),
                        ("stable-baselines3", {n for n in RUNS if "sb3" in n})):  # fmt: skip
        monkeypatch.setattr(identity, "library_version", bumped)
        assert changed(before, identities()) == moved, bump
        monkeypatch.undo()


def test_the_demonstrations_a_run_reads_are_part_of_it():
    args = RUNS["pendulum-mpac-all"] + ["demos=results/paper/demos/pendulum/demos.npz"]
    one = manifest("run", args, reads={"demos": "a" * 16})
    other = manifest("run", args, reads={"demos": "b" * 16})
    assert one["identity"] != other["identity"]
    assert f"demos=<{'a' * 16}>" in one["overrides"]  # what the file is, not where


def test_where_and_how_a_run_executes_is_not_part_of_it():
    args = RUNS["pong-mpac"]
    where = ["run_dir=x", "threads=2", "device=cpu", "logger=[csv,tensorboard]", "progress=log"]
    assert manifest("run", args)["identity"] == manifest("run", [*args, *where])["identity"]
    assert manifest("run", args)["identity"] != manifest("run", [*args, "seed=1"])["identity"]


# ----------------------------------------------------------------------------- conventions
def test_preferences_live_in_the_module_of_their_name():
    from mpac.preferences import REGISTRY, preference_module

    for name in REGISTRY:
        module = REGISTRY[name].__module__
        assert module == preference_module(name) == identity.preference_module(name)


def test_the_expert_composes_what_the_identity_says():
    from mpac.expert import FIXED

    assert FIXED == identity.EXPERT_FIXED


def test_planning_computes_identities_without_torch():
    code = ("import sys; from mpac.identity import manifest; "
            "manifest('run', ['env=pong', 'preferences=[entropy,gail]']); "
            "print('torch' in sys.modules)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_every_library_an_identity_reads_is_a_pinned_core_dependency():
    """A library a run imports but the core install lacks reads as "absent": a fresh install
    would compute other identities. constraints.txt pins exactly those libraries, each at this
    environment's version (a local label such as torch's +cpu aside)."""
    read: dict[str, str] = {}
    for entry in ("run", "expert", "demos"):
        for args in RUNS.values():
            read |= manifest(entry, args)["libraries"]
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = {re.split(r"[<>=!~\[ ;]", d, maxsplit=1)[0].lower() for d in project["dependencies"]}
    assert set(read) <= core, f"read by an identity but not a core dependency: {set(read) - core}"
    assert "absent" not in read.values()
    lines = (ROOT / "constraints.txt").read_text().splitlines()
    pins = dict(line.split("==") for line in lines if line and not line.startswith("#"))
    assert pins == {name: v.split("+")[0] for name, v in read.items()}
