"""Publishing a finished product: its config names where it lives from the results folder on."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mpac.plan.layout import portable
from mpac.plan.stage import main, make_portable, publish_staged
from mpac.runcheck import markers, run_problem
from mpac.runio import file_digests, file_sha256, write_json

ROOT = Path(__file__).resolve().parents[1]
MARKER = "identity-0123456789abcdef.json"


def staged(results: Path, config_lines: str) -> tuple[Path, Path]:
    """A finished run in its staging folder (config, metrics, summary), and its cell folder."""
    run_dir = results / "small" / "runs" / "pendulum" / "mpac" / "seed0"
    staging = Path(f"{run_dir}.staging")
    staging.mkdir(parents=True)
    (staging / "config.yaml").write_text(f"seed: 0\nrun_dir: {staging}\n{config_lines}")
    (staging / "metrics.csv").write_text("env_steps,eval_return_mean\n0,-1200.0\n")
    (staging / "summary.json").write_text(json.dumps({"final_return": -1200.0}))
    return staging, run_dir


def test_a_published_config_names_its_places_from_the_results_folder_on(tmp_path):
    results = tmp_path / "checkout" / "results"
    demos = results / "small" / "demos" / "pendulum" / "demos.npz"
    staging, run_dir = staged(results, f"demos: {demos}\n")
    publish_staged(staging, run_dir, MARKER, {"identity": "0123456789abcdef"})
    config = (run_dir / "config.yaml").read_text()
    assert "run_dir: results/small/runs/pendulum/mpac/seed0\n" in config
    assert "demos: results/small/demos/pendulum/demos.npz\n" in config
    assert str(tmp_path) not in config
    assert run_problem(run_dir) is None


def test_an_earlier_products_config_is_made_portable_and_stays_whole(tmp_path):
    results = tmp_path / "results"
    staging, run_dir = staged(results, "demos: null\n")
    publish_staged(staging, run_dir, MARKER, {"identity": "0123456789abcdef"})
    config = run_dir / "config.yaml"
    # as an earlier publisher left it: the path the workflow was given, digests to match
    config.write_text(config.read_text().replace("run_dir: results", f"run_dir: {results}"))
    summary = json.loads((run_dir / "summary.json").read_text())
    digests = file_digests(run_dir, ("metrics.csv", "config.yaml"))
    write_json(run_dir / "summary.json", {**summary, "files": digests})
    marker = markers(run_dir)[0]
    data = json.loads(marker.read_text())
    data["files"]["summary.json"] = file_sha256(run_dir / "summary.json")
    marker.write_text(json.dumps(data))
    assert run_problem(run_dir) is None and str(tmp_path) in config.read_text()

    assert main(["--portable", str(run_dir)]) == 0
    assert "run_dir: results/small/runs/pendulum/mpac/seed0\n" in config.read_text()
    assert run_problem(run_dir) is None  # summary and marker record the new config
    assert make_portable(run_dir) is False  # once is enough


def test_a_folder_that_is_no_finished_product_is_refused(tmp_path, capsys):
    assert main(["--portable", str(tmp_path)]) == 1
    assert "no summary.json" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("/srv/me/out/paper/runs/hopper/mpac/seed3", "out/paper/runs/hopper/mpac/seed3"),
        ("/srv/me/results/medium/experts/ms_pacman", "results/medium/experts/ms_pacman"),
        ("results/small/runs/pendulum/a2c/seed1", "results/small/runs/pendulum/a2c/seed1"),
        ("/data/policy.pt", "/data/policy.pt"),  # not in a results folder: as given
    ],
)
def test_portable_paths(path, expected):
    assert portable(path) == expected


def test_no_committed_product_names_a_machines_folder():
    configs = [p for p in (ROOT / "results").rglob("config.yaml") if ".staging" not in str(p)]
    assert configs
    absolute = [f"{p.relative_to(ROOT)}: {line}" for p in configs
                for line in p.read_text().splitlines()
                if line.startswith(("run_dir: /", "demos: /"))]  # fmt: skip
    assert not absolute, absolute[:5]
