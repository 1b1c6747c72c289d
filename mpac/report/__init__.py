"""The paper's artefacts from many runs: sweeps (what to run), tables and figures (what it showed).

- :mod:`mpac.plan.sweeps` reads ``sweeps/*.yaml`` into the cells (env, variant, seed) that the
  Snakemake workflow trains, with the budget of each scale, and checks that a cell shared by two
  artefacts is defined the same way in both (so it runs once).
- :mod:`mpac.report.stats` is the bootstrap confidence interval used everywhere.
- :mod:`mpac.report.runs` loads finished runs and says which are missing.
- :mod:`mpac.report.table` builds Table 1 (Markdown, LaTeX, CSV) beside the published numbers.
- :mod:`mpac.report.figures` draws the learning-curve and multiplier figures (PDF and PNG).

``python -m mpac.report --help`` lists the commands the workflow calls.
"""
