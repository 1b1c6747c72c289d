"""The numerics version: changes with the code and configs a run uses, not with the report."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mpac.numerics import EXCLUDED, PACKAGE, compute_numerics_version, numerics_version

LIBS = {"torch": "1.0"}


@pytest.fixture
def package(tmp_path) -> Path:
    """A copy of the package (no caches), beside a copy's tests/ and docs/."""
    copy = tmp_path / "mpac"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    for other in ("tests", "docs"):
        (tmp_path / other).mkdir()
        (tmp_path / other / "x.py").write_text("x = 1\n")
    (copy / "plan").mkdir(exist_ok=True)  # the planning code (another module) may not exist yet
    (copy / "plan" / "sweeps.py").write_text("x = 1\n")
    return copy


def version_after(package: Path, rel: str, text: str = "\n# edited\n") -> str:
    with (package / rel).open("a") as f:
        f.write(text)
    return compute_numerics_version(package, LIBS)


@pytest.mark.parametrize("rel", ["trainer.py", "conf/algo/mpac.yaml", "conf/env/_atari.yaml"])
def test_a_change_to_what_a_run_runs_changes_it(package, rel):
    before = compute_numerics_version(package, LIBS)
    assert version_after(package, rel) != before


@pytest.mark.parametrize("rel", ["report/__init__.py", "plan/sweeps.py", "record.py",
                                 "../tests/x.py", "../docs/x.py"])  # fmt: skip
def test_a_change_elsewhere_leaves_it(package, rel):
    before = compute_numerics_version(package, LIBS)
    assert version_after(package, rel) == before


def test_a_library_version_changes_it(package):
    assert compute_numerics_version(package, LIBS) != compute_numerics_version(
        package, {"torch": "1.1"}
    )


def test_every_library_it_reads_is_a_core_dependency():
    """A library the version reads but the core install lacks hashes as "absent": a fresh
    `pip install -e .` would compute another version and retrain every committed run (the peer,
    stable-baselines3, was once an extra)."""
    import re
    import tomllib

    from mpac.numerics import numerics_libraries

    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["project"]
    core = {re.split(r"[<>=!~\[ ;]", d, maxsplit=1)[0].lower() for d in project["dependencies"]}
    read = set(numerics_libraries())
    assert read <= core, f"in the numerics version but not a core dependency: {read - core}"
    assert "absent" not in numerics_libraries().values()


def test_the_constraints_pin_every_library_it_reads_at_the_installed_version():
    """`pip install -e . -c constraints.txt` (README) gives the versions the cache was made with:
    the file pins exactly the libraries the version reads, each at this environment's version
    (a local label such as torch's +cpu aside)."""
    from mpac.numerics import numerics_libraries

    lines = (PACKAGE.parent / "constraints.txt").read_text().splitlines()
    pins = dict(line.split("==") for line in lines if line and not line.startswith("#"))
    installed = {name: v.split("+")[0] for name, v in numerics_libraries().items()}
    assert pins == installed


def test_it_is_this_checkout_s():
    assert numerics_version() == compute_numerics_version()
    assert len(numerics_version()) == 16


def test_no_run_imports_what_is_left_out():
    """The argument for each exclusion: the modules a run can run never import it."""
    entry = ["mpac.train", "mpac.expert", "mpac.demos", "mpac.trainer", "mpac.peers.sb3"]
    code = (f"import sys; import {', '.join(entry)}\n"
            "print('\\n'.join(m for m in sys.modules if m.startswith('mpac')))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=PACKAGE.parent).stdout.split()  # fmt: skip
    left_out = {"mpac." + name.removesuffix(".py") for name in EXCLUDED}
    assert "mpac.trainer" in out
    assert not [m for m in out if any(m == x or m.startswith(x + ".") for x in left_out)]


def test_planning_says_why_no_cached_run_is_this_environments(tmp_path):
    """A CUDA torch build (2.13.0, not 2.13.0+cpu) is another numerics version: the workflow
    warns, naming the library, before it plans every run again."""
    import json

    from mpac.plan.check import cache_numerics_note

    results = tmp_path / "results"
    assert cache_numerics_note(results, "v-here") is None  # nothing cached: nothing to say
    made = {"torch": "2.13.0+cpu", "numpy": "2.4.6"}
    for seed in range(3):
        run = results / "paper" / "runs" / "pendulum" / "a2c" / f"seed{seed}"
        run.mkdir(parents=True)
        (run / "numerics-v-cache").touch()
        (run / "summary.json").write_text(json.dumps({"versions": made}))
    here = {"torch": "2.13.0", "numpy": "2.4.6"}
    note = cache_numerics_note(results, "v-here", here)
    assert note.startswith("no cached run is of this environment's numerics version v-here")
    assert "(the cache's: v-cache, 3 runs)" in note
    assert "torch 2.13.0+cpu there, 2.13.0 here" in note and "numpy" not in note
    assert "differs from the cache's (mpac/numerics.py)" in cache_numerics_note(
        results, "v-here", made
    )  # same libraries: the code differs
    assert cache_numerics_note(results, "v-cache", here) is None  # the cache is this version's
