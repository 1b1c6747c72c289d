"""Hydra config groups of ``mpac.train``: ``env/``, ``algo/``, ``preferences/``.

The files here are the one home of the names a run may use (an env is ``env/<name>.yaml``, an
algo ``algo/<name>.yaml``) and of each env's budgets; the sweep planner (:mod:`mpac.plan`) reads
them through the two functions below, without composing a whole run config.
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import Any

from omegaconf import OmegaConf


def group_names(group: str) -> tuple[str, ...]:
    """The options of a config group, e.g. ``group_names("env")``; ``_base`` files are not."""
    folder = resources.files(__name__) / group
    names = (p.name.removesuffix(".yaml") for p in folder.iterdir() if p.name.endswith(".yaml"))
    return tuple(sorted(n for n in names if not n.startswith("_")))


@cache
def group_option(group: str, name: str) -> dict[str, Any]:
    """One option with the files its ``defaults`` list names merged in, as Hydra merges them."""
    data = OmegaConf.create((resources.files(__name__) / group / f"{name}.yaml").read_text())
    defaults = list(data.pop("defaults", []))
    if "_self_" not in defaults:  # Hydra's default: the file itself last
        defaults.append("_self_")
    merged = OmegaConf.create()
    for parent in defaults:
        option = data if parent == "_self_" else group_option(group, parent)
        merged = OmegaConf.merge(merged, option)
    return OmegaConf.to_container(merged)
