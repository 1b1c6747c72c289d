"""Markdown from computed results: a Jinja2 environment over ``templates/`` and the few filters
that print numbers. Every word of the report around the numbers is in the templates."""

from __future__ import annotations

import html
import math
import re
from pathlib import Path
from typing import Any

from jinja2 import Environment, FileSystemLoader, StrictUndefined

from mpac.report.runs import seeds_text

TEMPLATES = Path(__file__).parent / "templates"


def _nan(x: Any) -> float:
    return math.nan if x is None else float(x)


def _or_na(x: Any, spec: str) -> str:
    """``x`` in the format ``spec``; "n/a" where there is no number (None or NaN)."""
    x = _nan(x)
    return "n/a" if math.isnan(x) else format(x, spec)


def num(x: Any, digits: int = 3) -> str:
    return _or_na(x, ".0f" if abs(_nan(x)) >= 100 else f".{digits}g")


def est(e: dict[str, Any] | None, digits: int = 3) -> str:
    """``mean [low, high]``; the mean alone where there is no interval."""
    if not e:
        return "n/a"
    if math.isnan(_nan(e.get("low"))):
        return num(e["mean"], digits)
    return f"{num(e['mean'], digits)} [{num(e['low'], digits)}, {num(e['high'], digits)}]"


def pct(x: Any, digits: int = 0) -> str:
    return _or_na(x, f".{digits}%")


def share(x: Any) -> str:
    """A share of the paper's budget: ``100%``, ``0.38%``."""
    return "100%" if _nan(x) == 1 else pct(x, 2 if _nan(x) < 0.1 else 0)


def tex(text: str) -> str:
    """``text`` with LaTeX's special characters escaped."""
    for char, escaped in (("\\", "\\textbackslash{}"), ("_", "\\_"), ("%", "\\%"), ("&", "\\&"),
                          ("#", "\\#")):  # fmt: skip
        text = text.replace(char, escaped)
    return text


def html_text(line: str) -> str:
    """A line of the Markdown as HTML: escaped, its ``**bold**`` bold."""
    return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(line))


def environment() -> Environment:
    env = Environment(
        loader=FileSystemLoader(TEMPLATES),
        undefined=StrictUndefined,  # a name the data lacks is an error, not an empty cell
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters.update(num=num, est=est, pct=pct, pval=lambda p: _or_na(p, ".2g"), share=share,
                       seeds=seeds_text, tex=tex, html=html_text, one=lambda x: _or_na(x, ".1f"),
                       steps=lambda n: f"{int(n):,}")  # fmt: skip
    env.tests["search"] = lambda value, text: text in str(value)
    return env


def render(template: str, **context: Any) -> str:
    return environment().get_template(template).render(**context)


def captions(**context: Any) -> dict[str, str]:
    """Each figure's caption (``templates/captions.j2``), for the report and Snakemake's."""
    module = environment().get_template("captions.j2").make_module(context)
    return {name: " ".join(module.caption(name).split()) for name in context["figure_names"]}
