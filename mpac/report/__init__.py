"""The paper's artefacts from many runs: tables, figures and the reproduction report.

What was run, and where it lives, is :mod:`mpac.plan` (the sweeps); this package reads it.

- :mod:`mpac.report.stats` is the bootstrap confidence interval used everywhere.
- :mod:`mpac.report.runs` loads finished runs and says which are missing.
- :mod:`mpac.report.table` builds Table 1 (Markdown, LaTeX, CSV) beside the published numbers.
- :mod:`mpac.report.figures` draws the learning-curve and multiplier figures (PDF and PNG).
- :mod:`mpac.report.claims` declares the paper's claims as data (what each part reads, its rule,
  its wording); :mod:`mpac.report.reproduction` computes them into results (``claims.json``) and
  :mod:`mpac.report.render` writes the report's Markdown from those results.
- :mod:`mpac.report.studied` tells planning which sweeps the robustness study reads, without
  importing the claims (cached per user).

``python -m mpac.report --help`` lists the commands the workflow calls.
"""
