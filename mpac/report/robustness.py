"""The robustness table, ``python -m mpac.report robustness`` (the workflow's ``robustness``
target): the study of :func:`mpac.report.reproduction.study` (each claim re-evaluated under each
reading of :mod:`mpac.report.readings`) from the runs there are, written as the report's section
(``.md``), one line per claim and column (``.csv``), every number (``.json``) and the claim x
reading grid as a picture (``.png``, the figure of the report's section).
"""

from __future__ import annotations

import json
from pathlib import Path

from mpac.plan.sweeps import REPRODUCTION
from mpac.report import render
from mpac.report.figures import save_png, study_figure
from mpac.report.readings import STUDY, Study
from mpac.report.reproduction import load_context, study, to_json

# --- the artefact: python -m mpac.report robustness ----------------------------------------------


def write(found: Study, prefix: str | Path) -> list[Path]:
    """``prefix.md`` (the report's section), ``.csv`` (one row per claim and column),
    ``.json`` (every number) and ``.png`` (the claim x reading grid); returns the paths."""
    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    files = {
        ".md": "\n".join(render.robustness_section(found, heading="#")) + "\n",
        ".csv": render.robustness_csv(found),
        ".json": json.dumps(to_json(found), indent=1, allow_nan=False) + "\n",
    }
    paths = []
    for suffix, text in files.items():
        path = prefix.with_suffix(suffix)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
        paths.append(path)
    paths.append(save_png(study_figure(found), prefix.with_suffix(".png")))
    return paths


def make_study(
    out: str | Path,
    results: str | Path = "results",
    sweeps: str | Path = "sweeps",
    scale: str = REPRODUCTION,
    seeds: tuple[int, ...] | None = None,
) -> list[Path]:
    """The robustness table from the runs there are (a cell without them is pending). The
    claims it re-evaluates quote no published number, so it reads none."""
    found = study(load_context(results, sweeps, None, scale), seeds=seeds)
    if found is None:
        raise ValueError(f"no {STUDY} sweep in {sweeps}")
    return write(found, out)
