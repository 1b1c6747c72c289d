"""The code version in a summary: a commit, dirty only when the code, not its outputs, changed."""

import subprocess
from pathlib import Path

from mpac.runio import code_version


def git(root: Path, *args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=root, capture_output=True, text=True, check=True
    ).stdout.strip()


def make_repo(root: Path) -> str:
    git(root, "init", "-q")
    (root / "mpac").mkdir()
    (root / "mpac" / "algo.py").write_text("x = 1\n")
    for out in ("results", "paper"):
        (root / out).mkdir()
        (root / out / "run.csv").write_text("1\n")
    git(root, "add", ".")
    git(root, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    return git(root, "rev-parse", "--short=12", "HEAD")


def test_clean_tree_is_the_commit(tmp_path):
    commit = make_repo(tmp_path)
    assert code_version(tmp_path) == commit


def test_rewritten_or_deleted_outputs_do_not_make_it_dirty(tmp_path):
    commit = make_repo(tmp_path)
    (tmp_path / "results" / "run.csv").unlink()  # what a forced rerun does first
    (tmp_path / "paper" / "run.csv").write_text("2\n")
    (tmp_path / "results" / "new.csv").write_text("3\n")
    assert code_version(tmp_path) == commit


def test_changed_or_new_code_makes_it_dirty(tmp_path):
    commit = make_repo(tmp_path)
    (tmp_path / "mpac" / "algo.py").write_text("x = 2\n")
    assert code_version(tmp_path) == f"{commit}-dirty"
    git(tmp_path, "checkout", "-q", "--", "mpac/algo.py")
    (tmp_path / "mpac" / "new_preference.py").write_text("y = 1\n")
    assert code_version(tmp_path) == f"{commit}-dirty"


def test_outside_git_it_is_the_package_version(tmp_path):
    assert code_version(tmp_path).startswith("mpac-")
